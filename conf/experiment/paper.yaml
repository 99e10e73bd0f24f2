# @package _global_
# MT-π at the paper's sizes: the defaults of conf/run.yaml (ResNet-18, the U-Net, retargeting on,
# 25 robot + 100 human demos). Named so a sweep can list it beside paper_dp and paper_act; a GPU.
# The paper's sizes, not tuned on any split.
