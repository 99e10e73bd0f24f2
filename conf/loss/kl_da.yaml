# @package loss
kl_weight: 1.0
da_weight: 0.5
