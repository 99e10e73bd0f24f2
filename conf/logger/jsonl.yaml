# @package logger
# metrics.jsonl in the run directory (always written, whatever the logger)
name: jsonl
