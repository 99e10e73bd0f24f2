# @package loss
# + domain-adversarial classifier behind gradient reversal (DANN schedule on training progress)
kl_weight: 0.0
da_weight: 0.5
