# @package loss
# + KL between human and robot embedding distributions (MimicPlay); the paper's lambda_KL = 1
kl_weight: 1.0
da_weight: 0.0
