"""
Pure core: airframe parameters, the paper's power models, fitting forms, baselines.

Nothing below this package imports rclpy, so it runs and is tested with plain pytest.
"""
