"""Hand-made QGroundControl plans around one home: the parts of the plan tests."""

import json

from uav_power_estimator.core.geodesy import Geodetic, geodetic_from_enu

HOME = Geodetic(47.0, 8.0, 400.0)


def item(command, params, frame=3):
    """Return a simple item of ``command`` with its seven params."""
    return {'type': 'SimpleItem', 'command': command, 'frame': frame, 'params': params,
            'autoContinue': True}


def at(east, north, up, command=16, hold=0.0):
    """Return an item at ``east``, ``north`` of home and ``up`` above it."""
    fix = geodetic_from_enu(east, north, 0.0, HOME)
    return item(command, [hold, 0, 0, None, fix.latitude_deg, fix.longitude_deg, up])


def plan(items, **mission):
    """Return the JSON text of a plan of ``items``; ``mission`` adds keys to its mission."""
    return json.dumps({'fileType': 'Plan', 'version': 1, 'groundStation': 'QGroundControl',
                       'mission': {'version': 2, 'items': items, 'hoverSpeed': 5,
                                   'plannedHomePosition': [HOME.latitude_deg,
                                                           HOME.longitude_deg,
                                                           HOME.altitude_m], **mission}})


#: A take-off to 30 m at home.
TAKEOFF = item(22, [0, 0, 0, None, HOME.latitude_deg, HOME.longitude_deg, 30])
#: A delivery: out 100 m, land, let go, wait, take off again, 80 m on, land.
DELIVERY = [TAKEOFF, at(100, 0, 30), at(100, 0, 0, command=21),
            item(211, [1, 0, 0, 0, 0, 0, 0], frame=2),  # the gripper lets go
            item(93, [10, -1, -1, -1, 0, 0, 0], frame=2),  # 10 s on the ground
            item(22, [0, 0, 0, None, 0, 0, 30]), at(100, 80, 30),
            at(100, 80, 0, command=21)]
