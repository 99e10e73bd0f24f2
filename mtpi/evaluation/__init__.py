"""Closed-loop evaluation: the evaluator (any policy, on the robot), running many test scenes,
the summary line, videos and pictures of the plans.

    from mtpi.evaluation.job import run_eval        # an EvalConfig -> results.json
"""
