# @package loss
# KL at the paper's weight and the domain-adversarial term at the default of loss=da
kl_weight: 1.0
da_weight: 0.05
