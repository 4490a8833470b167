"""Bag adapters: read and write recorded flights with rosbags (no rclpy needed)."""
