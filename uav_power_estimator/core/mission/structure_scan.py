"""
QGroundControl's structure scan (complex item ``StructureScan``, version 3) as waypoints.

The rule is QGroundControl's own (``StructureScanComplexItem::appendMissionItems``).
A structure scan is stored by its parameters, without flattened items:

- the flight polygon is the structure's ``polygon`` moved out by
  ``CameraCalc.DistanceToSurface`` (each edge shifted along its outward normal, each vertex
  where the shifted edges meet, as ``QGCMapPolygon::offset`` does);
- an entrance waypoint at the polygon's entry vertex (``EntryVertex``, 0 when absent) at
  ``EntranceAltitude``;
- ``Layers`` layers, each a loop from the entry vertex round every vertex and back to it,
  the first at ``StructureHeight`` less half a layer from the top (``StartFromTop``), else
  ``ScanBottomAlt`` plus half a layer, the next a layer (``CameraCalc.AdjustedFootprintFrontal``)
  further down or up;
- an exit waypoint where the entrance was.

Heights are relative to home, as QGroundControl writes these waypoints (frame 3). The
camera and gimbal commands between them use no energy of their own and are left out.
"""

import math
from typing import Any, Dict, List, Mapping, Sequence, Tuple

from ..geodesy import enu_from_geodetic, Geodetic, geodetic_from_enu

#: The structure-scan versions read (QGroundControl 4 writes 3).
VERSIONS = (3,)

Point = Tuple[float, float]


class StructureScanError(ValueError):
    """A structure scan that cannot be flown; the message names the field."""


def _number(item: Mapping[str, Any], key: str) -> float:
    value = item.get(key)
    if isinstance(value, bool) or not isinstance(value, (int, float)) or \
            not math.isfinite(value):
        raise StructureScanError(f'StructureScan {key} {value!r} is not a number')
    return float(value)


def offset_polygon(points: Sequence[Point], distance_m: float) -> List[Point]:
    """
    Return a polygon moved out by ``distance_m``: edges shifted, vertices where they meet.

    :raises StructureScanError: for fewer than three vertices, or a zero-area polygon.
    """
    count = len(points)
    if count < 3:
        raise StructureScanError('StructureScan polygon has fewer than 3 vertices')
    area = 0.5 * sum(points[i][0] * points[(i + 1) % count][1]
                     - points[(i + 1) % count][0] * points[i][1] for i in range(count))
    if area == 0.0:
        raise StructureScanError('StructureScan polygon has no area')
    # Counter-clockwise: the outward normal of an edge is on its right.
    side = 1.0 if area > 0.0 else -1.0
    shifted = []
    for i in range(count):
        (x0, y0), (x1, y1) = points[i], points[(i + 1) % count]
        length = math.hypot(x1 - x0, y1 - y0)
        if length == 0.0:
            raise StructureScanError(f'StructureScan polygon repeats vertex {i}')
        nx, ny = side * (y1 - y0) / length, -side * (x1 - x0) / length
        shifted.append(((x0 + nx * distance_m, y0 + ny * distance_m),
                        (x1 + nx * distance_m, y1 + ny * distance_m)))
    out = []
    for i in range(count):
        (a, b), (c, d) = shifted[i - 1], shifted[i]
        out.append(_meet(a, b, c, d))
    return out


def _meet(a: Point, b: Point, c: Point, d: Point) -> Point:
    """Return where the lines ab and cd meet (b, for parallel lines)."""
    r = (b[0] - a[0], b[1] - a[1])
    s = (d[0] - c[0], d[1] - c[1])
    cross = r[0] * s[1] - r[1] * s[0]
    if abs(cross) < 1e-12 * (math.hypot(*r) * math.hypot(*s) or 1.0):
        return b
    t = ((c[0] - a[0]) * s[1] - (c[1] - a[1]) * s[0]) / cross
    return (a[0] + t * r[0], a[1] + t * r[1])


def structure_scan_items(item: Mapping[str, Any], home: Geodetic) -> List[Dict[str, Any]]:
    """
    Return the waypoints of a structure scan, as QGroundControl simple items (frame 3).

    :raises StructureScanError: naming the field that cannot be read.
    """
    version = item.get('version')
    if version not in VERSIONS or isinstance(version, bool):
        raise StructureScanError(f'StructureScan version {version!r} is not one this reader '
                                 f'flies ({", ".join(map(str, VERSIONS))})')
    camera = item.get('CameraCalc')
    if not isinstance(camera, dict):
        raise StructureScanError('StructureScan has no CameraCalc')
    distance = _number(camera, 'DistanceToSurface')
    layer = _number(camera, 'AdjustedFootprintFrontal')
    layers = _number(item, 'Layers')
    if not (layer > 0.0 and layers >= 1 and layers == int(layers) and layers <= 10_000):
        raise StructureScanError(f'StructureScan Layers {layers:g} of '
                                 f'{layer:g} m (whole layers of a positive height)')
    polygon = item.get('polygon')
    if not isinstance(polygon, list):
        raise StructureScanError('StructureScan has no polygon')
    local = []
    for vertex in polygon:
        if not (isinstance(vertex, list) and len(vertex) >= 2):
            raise StructureScanError(f'StructureScan polygon vertex {vertex!r}')
        east, north, _ = enu_from_geodetic(float(vertex[0]), float(vertex[1]), 0.0, home)
        local.append((float(east), float(north)))
    flight = offset_polygon(local, distance)
    entry = int(item.get('EntryVertex', 0) or 0) % len(flight)
    top = bool(item.get('StartFromTop', False))
    altitude = (_number(item, 'StructureHeight') - layer / 2.0 if top
                else _number(item, 'ScanBottomAlt') + layer / 2.0)
    entrance = _number(item, 'EntranceAltitude')
    order = [flight[(entry + k) % len(flight)] for k in range(len(flight) + 1)]
    heights = [entrance] + [altitude + (-layer if top else layer) * n
                            for n in range(int(layers)) for _ in order] + [entrance]
    points = [order[0]] + [p for _ in range(int(layers)) for p in order] + [order[0]]
    out = []
    for (east, north), up in zip(points, heights):
        fix = geodetic_from_enu(east, north, 0.0, home)
        out.append({'type': 'SimpleItem', 'command': 16, 'frame': 3, 'autoContinue': True,
                    'params': [0, 0, 0, None, fix.latitude_deg, fix.longitude_deg, up]})
    return out
