"""
The airframe learner beside the models it adapts, for the estimator.

Three models of one configuration: the loaded one (the file's, with the file's learned
values), the unadapted one (no learned values: the learner's regressors) and the
learned one (the loaded coefficients with what has been learned so far, rebuilt only
when the learner has been taught). :mod:`.learning` says what teaches the learner.
"""

import math
from typing import Dict, Optional, Tuple

import numpy as np

from .coefficients import Coefficients
from .config import build_power_model, ModelConfig
from .learning import (
    AirframeLearner, LearnedState, LearningOptions, NAMES, NEUTRAL, next_flight,
    REFERENCE_SPEED_MPS)
from .namespaces import LearningSettings
from .power_model import PowerModel
from .samples import VelocityUpdate
from .speed_mix import SpeedMix
from .wind_learning import LEVEL_MPS, WindLearner


class LearnedModel:
    """The learner of an airframe and the learned model it gives."""

    def __init__(self) -> None:
        """Start with no configuration (see :meth:`reconfigure`)."""
        self._learner: Optional[AirframeLearner] = None
        self._adapted: Optional[PowerModel] = None
        #: The wind learned in flight (``learning.wind_sd_mps`` above 0), else None.
        self.wind: Optional[WindLearner] = None
        self._wind_settings: Tuple[float, float, float] = (0.0, 0.0, 0.0)

    def reconfigure(self, config: ModelConfig, model: PowerModel,
                    coefficients: Tuple[Coefficients, Coefficients], *,
                    latest: Optional[VelocityUpdate] = None) -> None:
        """
        Adopt a configuration; what has been learned is kept.

        :param model: the loaded model of ``config``.
        :param coefficients: :func:`.config.model_coefficients` of ``config``.
        :param latest: the latest velocity update, which the old model predicted.
        """
        self._config, self._model, self._coefficients = config, model, coefficients
        self._old_update = latest
        self._raw = (model if config.learned.neutral else
                     build_power_model(config, learned=NEUTRAL, coefficients=coefficients))
        options = LearningOptions.from_settings(config.learning)
        if self._learner is None:
            self._learner = AirframeLearner(config.learned, options)
        else:
            self._learner.reconfigure(options)
        self._adapted = None
        self._reconfigure_wind(config.learning)

    def _reconfigure_wind(self, settings: LearningSettings) -> None:
        """Keep the wind learned so far while its settings hold; start it afresh else."""
        wanted = (settings.wind_sd_mps, settings.wind_drift_mps_per_min,
                  settings.power_noise_fraction)
        if not settings.wind_sd_mps > 0.0:
            self.wind = None
        elif self.wind is None or self._wind_settings != wanted:
            self.wind = WindLearner(prior_sd_mps=wanted[0], drift_mps_per_min=wanted[1],
                                    noise_fraction=wanted[2],
                                    publish_sd_mps=settings.wind_publish_sd_mps)
        if self.wind is not None:  # publishing more or less keeps what was learned
            self.wind.publish_sd_mps = settings.wind_publish_sd_mps
        self._wind_settings = wanted

    def wind_estimate(self) -> Tuple[float, float]:
        """Return the learned wind (x, y) in the velocity's frame (NaN: not known)."""
        return self.wind.estimate() if self.wind is not None else (math.nan, math.nan)

    def start_from(self, state: LearnedState) -> None:
        """Start the flight's learning from what an earlier flight learned (next_flight)."""
        options = LearningOptions.from_settings(self._config.learning)
        self._learner = AirframeLearner(next_flight(state, options), options)
        self._adapted = None

    @property
    def learner(self) -> AirframeLearner:
        """Return the airframe's in-flight Kalman filter."""
        assert self._learner is not None
        return self._learner

    def adapted(self) -> PowerModel:
        """Return the learned model: the loaded one with what has been learned so far."""
        if self._adapted is None:
            self._adapted = build_power_model(self._config, learned=self.learner.state(),
                                              coefficients=self._coefficients)
        return self._adapted

    def mean_level_power(self, mix: SpeedMix) -> float:
        """
        Return the learned model's power of level flight averaged over a speed mix, cheaply.

        The learned values enter the level power linearly (:func:`.learning.adapted_coefficients`):
        k_h x the unadapted rotor power, plus f x the hover power x (v / 10 m/s)^2, plus
        the parasite power. The mix keeps the means of the three parts at its bins
        (:meth:`.speed_mix.SpeedMix.set_columns`), so each call is a few multiplications,
        not an evaluation of the model; ``test_published_outputs`` holds it equal to
        :meth:`adapted`'s. NaN before any speed.
        """
        raw = self._raw
        if mix.columns_owner is not raw:
            speeds_mps = mix.speeds_mps
            level = raw.power_array(speeds_mps, 0.0)[0]
            parasite_w = raw.coefficients.c5 * speeds_mps ** 3
            offset_w = raw.hover_power_w * (speeds_mps / REFERENCE_SPEED_MPS) ** 2
            mix.set_columns(raw, np.vstack((level - parasite_w, offset_w, parasite_w)))
        rotor, offset, parasite = mix.means()
        k_h, f = self.learner.values[:2]
        return k_h * rotor + f * offset + parasite

    def level_power(self, horizontal_mps: float) -> float:
        """Return the learned model's power of level flight at one speed (:meth:`learn`)."""
        rotor, parasite, _ = self._raw.parts(horizontal_mps, 0.0)
        return self._level(rotor, parasite, horizontal_mps)

    def _level(self, rotor_w: float, parasite_w: float, horizontal_mps: float) -> float:
        """Return the learned level power from the unadapted model's parts (linear)."""
        k_h, f = self.learner.values[:2]
        ratio = horizontal_mps / REFERENCE_SPEED_MPS
        return k_h * rotor_w + f * self._raw.hover_power_w * ratio * ratio + parasite_w

    def share(self, horizontal_mps: float, vertical_mps: float) -> float:
        """Return the learned model's power over the loaded one's at a velocity (1: none)."""
        base = self._model.power(horizontal_mps, vertical_mps)[0]
        return (self.adapted().power(horizontal_mps, vertical_mps)[0] / base
                if base > 0.0 else 1.0)

    def scales(self, speed_mps: float) -> Tuple[float, float]:
        """
        Return the learned model's power over the loaded one's for the mission's tables.

        In level flight at ``speed_mps`` (the return's speed) for the legs, and in the
        landing's descent (``mission.descent_speed_mps``, straight down) for the final
        landings, so that each part of the energy scales by what was learned of it.
        """
        return (self.share(speed_mps, 0.0),
                self.share(0.0, -self._config.mission.descent_speed_mps))

    def learn(self, stamp_s: float, measured: float, latest: VelocityUpdate, *,
              airborne: bool, max_dynamic_fraction: float, teach: bool,
              thrust: float = 1.0) -> float:
        """
        Teach the learner one battery sample at the latest velocity (when ``teach``).

        :param thrust: the thrust's factor on the steady power (:mod:`.thrust`; 1: none).
        :returns: the learned model's power at that velocity, times ``thrust``, dynamic
            terms included (``power/adapted``), after the sample taught.

        The learner is taught the measured power less the model's dynamic terms (kinetic
        energy, power lead), over the thrust's factor: what the steady model it learns
        should have given at the weight. It is taught while those terms stay within
        ``max_dynamic_fraction`` of the steady power.

        The learned values enter (B5) linearly (:func:`.learning.adapted_coefficients`):
        the rotor power scales by k_h, level flight gains f P_h (V / 10 m/s)^2, and the
        vertical power of a climb scales by k_c, of a descent by k_d (C7, C8, C9 scaled
        together).
        So the learned model's power is the unadapted model's parts, the learner's
        regressors, weighted by the learned values, with no model rebuilt per sample;
        ``test_learning`` holds it equal to :meth:`adapted`'s.
        """
        horizontal, up = latest.air_horizontal_speed_mps, latest.air_vertical_speed_mps
        raw = self._raw
        steady = latest.steady_power_w
        if raw is self._model and latest is not self._old_update:
            # (B5) is level flight plus a vertical part of the vertical speed alone, so the
            # latest steady power (the same model's) gives the vertical part.
            level = raw.power(horizontal, 0.0)[0]
            parasite = raw.c5 * horizontal * horizontal * horizontal
            rotor, vertical = level - parasite, steady - level
        else:
            rotor, parasite, vertical = raw.parts(horizontal, up)
        learner = self._learner
        assert learner is not None
        dynamic = latest.predicted_power_w - steady
        is_steady = abs(dynamic) <= max_dynamic_fraction * steady
        steady_measured = (measured - dynamic) / thrust
        if teach:
            taught = learner.update(
                stamp_s, steady_measured, rotor_w=rotor, parasite_w=parasite,
                vertical_w=vertical, hover_w=raw.hover_power_w, horizontal_mps=horizontal,
                vertical_mps=up, airborne=airborne, steady=is_steady)
            if taught is not None:
                self._adapted = None
        if self.wind is not None:  # in steady level flight, at the ground velocity
            self.wind.update(stamp_s, steady_measured, latest.ground_x_mps,
                             latest.ground_y_mps,
                             level_power=self.level_power, hover_w=raw.hover_power_w,
                             teach=airborne and is_steady and abs(up) <= LEVEL_MPS)
        k_h, f, k_c, k_d = learner.values
        ratio = horizontal / REFERENCE_SPEED_MPS
        # _level's sum, written out: once per battery sample.
        adapted = (k_h * rotor + f * raw.hover_power_w * ratio * ratio + parasite
                   + (k_c if up > 0.0 else k_d) * vertical)
        return adapted * thrust + dynamic

    def values(self, *, learning: bool, adapted_power_w: float) -> Dict[str, str]:
        """
        Return what the diagnostics say of the learner.

        :param learning: whether learning is on.
        :param adapted_power_w: the last battery update's adapted power.
        """
        learner = self.learner
        values = {'learning': 'on' if learning else 'off',
                  'learned_samples': str(learner.samples),
                  'learning_taught': learner.last_taught or 'nothing'}
        for name, value, sd in zip(NAMES, learner.values, learner.sd):
            values[f'learned_{name}'] = f'{value:.4f} +- {sd:.4f}'
        values['adapted_power_w'] = 'nan' if not math.isfinite(adapted_power_w) \
            else f'{adapted_power_w:.2f}'
        return values
