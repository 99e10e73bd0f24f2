# @package loss
# + domain-adversarial classifier behind gradient reversal (DANN schedule on training progress).
# Weight 0.05: at 0.5 the reversed gradient on the encoder reached 4-24x the diffusion term's and
# the features collapsed (lift, quickstart: held-out robot error 10.4 px = no motion, alarm at
# step 650). The paper tunes lambda_DA in [0, 1] to the human:robot ratio; its values are not released.
kl_weight: 0.0
da_weight: 0.05
