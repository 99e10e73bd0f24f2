# @package retarget
enabled: false
