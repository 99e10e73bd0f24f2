# @package loss
# the diffusion loss alone (no image-alignment term)
kl_weight: 0.0
da_weight: 0.0
