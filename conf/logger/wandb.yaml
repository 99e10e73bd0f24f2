# @package logger
# also log to wandb; offline unless logger.mode=online
name: wandb
project: mtpi
mode: offline
