"""Copies of real bags with a topic more: the bags a recorder of every topic writes."""

from uav_power_estimator.sources.bags.metadata import bag_custom_data
from uav_power_estimator.sources.bags.reader import open_bag
from uav_power_estimator.sources.bags.writer import open_bag_writer


def with_a_second_pose(bag, out, topic):
    """Copy a bag, raw, and add its pose again as ``topic``."""
    with open_bag(bag) as reader, open_bag_writer(out, storage='mcap',
                                                  custom_data=bag_custom_data(bag)) as writer:
        for connection, log_ns, raw in reader.messages():
            writer.write_raw(connection.topic, connection.msgtype, log_ns, raw)
            if connection.topic == '/mavros/local_position/pose':
                writer.write_raw(topic, connection.msgtype, log_ns, raw)
    return out
