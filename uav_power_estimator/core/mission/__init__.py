"""Mission energy: plans in, the energy to fly them and to get home out (pure core)."""
