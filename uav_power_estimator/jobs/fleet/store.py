"""
The samples of a fleet's flights, spilled to the output folder as they come.

A worker that sees the store (a local process, or a Dask worker on the client's machine
or a shared file system: it finds the store's token) writes a flight's samples itself;
any other sends them back for the client to write. So the memory of a worker and of the
client stays bounded whatever the fleet's size.
"""

from pathlib import Path
import secrets
import shutil
from typing import Mapping

import numpy as np

from ...core.dataset import AlignedFlight


_TOKEN = 'token'


_ARRAYS = ('stamp_s', 'horizontal_speed_mps', 'vertical_speed_mps', 'measured_power_w',
           'height_m', 'weight_n')


class SampleStore:
    """Each flight's samples in the air, on disk as they arrive (the client's memory)."""

    def __init__(self, folder: Path) -> None:
        """
        Keep the samples in ``folder`` (created; removed by :meth:`remove`).

        A store that is new, or whose token is gone, gets a fresh random token: a worker
        writes to the store only where it finds that token (:meth:`reachable`).
        """
        self.folder = folder
        folder.mkdir(parents=True, exist_ok=True)
        try:
            self.token = (folder / _TOKEN).read_text()
        except OSError:
            self.token = secrets.token_hex(16)
            (folder / _TOKEN).write_text(self.token)

    @staticmethod
    def reachable(folder: str, token: str) -> bool:
        """Tell whether this process sees the store of ``token`` at ``folder``."""
        try:
            return bool(token) and (Path(folder) / _TOKEN).read_text() == token
        except OSError:
            return False

    def _path(self, index: int) -> Path:
        return self.folder / f'flight_{index:07d}.npy'

    def put(self, index: int, samples: AlignedFlight) -> None:
        """Store one flight's samples."""
        np.save(self._path(index), np.stack([getattr(samples, name) for name in _ARRAYS]))

    def get(self, index: int) -> AlignedFlight:
        """Return one flight's samples."""
        return AlignedFlight(*np.load(self._path(index)))

    def gather(self, sizes: Mapping[int, int], every: int = 1) -> AlignedFlight:
        """
        Return the stored flights' samples together, every ``every``-th of each.

        :param sizes: each flight's index and its number of samples, in the order wanted.
            The arrays are filled one flight at a time, so that the client holds one
            flight's table beside the result, whatever the fleet's size.
        """
        kept = {index: -(-size // every) for index, size in sizes.items()}  # ceil
        table = np.empty((len(_ARRAYS), sum(kept.values())))
        at = 0
        for index, count in kept.items():
            part = np.load(self._path(index))[:, ::every]
            if part.shape[1] != count:
                raise RuntimeError(f'the sample store of flight {index} holds '
                                   f'{part.shape[1] * every} samples, not {sizes[index]}')
            table[:, at:at + count] = part
            at += count
        return AlignedFlight(*table)

    def remove(self) -> None:
        """Delete the stored samples."""
        shutil.rmtree(self.folder, ignore_errors=True)
