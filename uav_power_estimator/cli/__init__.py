"""The ``uav-power`` command line: thin adapters over the core."""
