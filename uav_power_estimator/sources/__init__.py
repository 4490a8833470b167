"""
Recorded flights to samples.

bags/ (rosbags), logs/ (pyulog, pymavlink), flights.py (any bag or log), the topics and the
one message-to-sample conversion. Never imports jobs/, ros/ or cli/.
"""
