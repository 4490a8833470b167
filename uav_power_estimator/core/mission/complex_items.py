"""QGroundControl's complex items (survey, corridor scan, structure scan) as simple items."""

from typing import Any, List, Mapping, Tuple

from .steps import fail
from .structure_scan import structure_scan_items, StructureScanError
from ..geodesy import Geodetic

#: The versions of each complex item QGroundControl writes (survey 4 and 5 carry the
#: flattened items; older ones are refused for the want of them). A structure scan
#: carries none: its waypoints are made from its parameters.
COMPLEX_ITEM_VERSIONS = {'survey': (2, 3, 4, 5), 'CorridorScan': (1, 2, 3), 'StructureScan': (3,)}


def complex_items(item: Mapping[str, Any], where: str, source: str, home: Geodetic
                  ) -> List[Tuple[str, Mapping[str, Any]]]:
    """
    Return the simple items a complex item stands for, each with where it comes from.

    :raises InputError: naming the item, for a kind or a version not read, or a complex
        item without what it needs.
    """
    kind = item.get('complexItemType')
    if kind not in COMPLEX_ITEM_VERSIONS:
        raise fail(source, f'{where}: complex item {kind!r} is not supported (survey, '
                   'corridor scan and structure scan are)')
    version = item.get('version')
    if version not in COMPLEX_ITEM_VERSIONS[kind] or isinstance(version, bool):
        raise fail(source, f'{where}: {kind} version {version!r} is not one QGroundControl '
                   f'writes ({", ".join(map(str, COMPLEX_ITEM_VERSIONS[kind]))})')
    if kind == 'StructureScan':
        try:
            inner: Any = structure_scan_items(item, home)
        except StructureScanError as error:
            raise fail(source, f'{where}: {error}') from None
    else:
        transect = item.get('TransectStyleComplexItem')
        inner = transect.get('Items') if isinstance(transect, dict) else None
    if not isinstance(inner, list) or not inner:
        raise fail(source, f'{where}: {kind} has no flattened TransectStyleComplexItem.Items')
    out: List[Tuple[str, Mapping[str, Any]]] = []
    for j, sub in enumerate(inner):
        if not isinstance(sub, dict) or sub.get('type') != 'SimpleItem':
            raise fail(source, f'{where}.{j}: not a simple item')
        out.append((f'{where}.{j}', sub))
    return out
