"""The physical description of a multi-rotor airframe (the paper's Table 1)."""

from dataclasses import dataclass, replace
import math

from .parameters import default_of


@dataclass(frozen=True)
class Airframe:
    """
    Physical parameters of a multi-rotor UAV, in SI units.

    Build it through :func:`uav_power_estimator.core.config.load_config` or
    :func:`uav_power_estimator.core.config.config_from_mapping`, which validate every
    value; the constructor itself does not.

    :ivar rotors: number of rotors n.
    :ivar mass_kg: mass without payload.
    :ivar payload_kg: payload mass.
    :ivar gravity_mps2: gravitational acceleration g.
    :ivar air_density_kgpm3: air density rho.
    :ivar rotor_disc_area_m2: disc area A of one rotor.
    :ivar rotor_radius_m: rotor radius R (cancels out of the multi-rotor models).
    :ivar rotor_solidity: rotor solidity s.
    :ivar profile_drag_coefficient: profile drag coefficient delta.
    :ivar induced_power_correction: induced power correction k.
    :ivar thrust_coefficient: thrust coefficient C_T.
    :ivar hover_induced_velocity_mps: v0 as given; 0 means derive the per-rotor value.
    :ivar fuselage_flat_plate_area_horizontal_m2: S_FP_par.
    :ivar fuselage_flat_plate_area_vertical_m2: S_FP_perp.
    :ivar max_forward_speed_mps: upper bound of forward speeds for optimal speeds.
    :ivar max_ascent_speed_mps: upper bound of ascent speeds for optimal speeds.
    :ivar max_descent_speed_mps: upper bound of descent speeds for optimal speeds.
    """

    rotors: int
    mass_kg: float
    air_density_kgpm3: float
    rotor_disc_area_m2: float
    rotor_solidity: float
    profile_drag_coefficient: float
    induced_power_correction: float
    thrust_coefficient: float
    fuselage_flat_plate_area_horizontal_m2: float
    fuselage_flat_plate_area_vertical_m2: float
    payload_kg: float = default_of('airframe.payload_kg')
    gravity_mps2: float = default_of('airframe.gravity_mps2')
    rotor_radius_m: float = default_of('airframe.rotor_radius_m')
    hover_induced_velocity_mps: float = default_of('airframe.hover_induced_velocity_mps')
    max_forward_speed_mps: float = default_of('airframe.max_forward_speed_mps')
    max_ascent_speed_mps: float = default_of('airframe.max_ascent_speed_mps')
    max_descent_speed_mps: float = default_of('airframe.max_descent_speed_mps')

    @property
    def weight_n(self) -> float:
        """Weight W = (mass + payload) g, in N."""
        return (self.mass_kg + self.payload_kg) * self.gravity_mps2

    @property
    def rotor_weight_n(self) -> float:
        """Weight carried by one rotor, W_r = W / n, in N."""
        return self.weight_n / self.rotors

    @property
    def per_rotor_hover_induced_velocity_mps(self) -> float:
        """Momentum-theory induced velocity of one rotor in hover, sqrt(W / (2 n rho A))."""
        return math.sqrt(self.weight_n
                         / (2.0 * self.rotors * self.air_density_kgpm3
                            * self.rotor_disc_area_m2))

    @property
    def v0_mps(self) -> float:
        """
        Return the v0 the models use: the explicit value if given, else the per-rotor one.

        The paper's Table 1 gives 6.325 m/s, which is sqrt(W / (2 rho A)) for one rotor
        carrying the whole weight of 20 N. For a multi-rotor, each rotor carries W / n, so
        its induced velocity is sqrt(W / (2 n rho A)) (3.16 m/s for n = 4).
        """
        if self.hover_induced_velocity_mps > 0.0:
            return self.hover_induced_velocity_mps
        return self.per_rotor_hover_induced_velocity_mps

    def with_rotors(self, rotors: int) -> 'Airframe':
        """Return a copy with another rotor count, everything else unchanged."""
        return replace(self, rotors=int(rotors))

    def with_payload(self, payload_kg: float) -> 'Airframe':
        """Return a copy carrying another payload."""
        return replace(self, payload_kg=float(payload_kg))
