"""
The airborne rule for streams without a height: which samples count as in the air.

One rule, shared by the live estimator, the replay summary and the demo, so that the
node and the offline tools agree on what "in the air" means. The benchmark protocol of
:mod:`.evaluation`, which has heights, counts samples above
:data:`.evaluation.MIN_HEIGHT_M` instead.
"""

import math

#: Online, a sample is in the air when measured power exceeds this fraction of the prediction.
AIRBORNE_FRACTION_OF_PREDICTION = 0.5


def in_the_air(measured_w: float, predicted_w: float) -> bool:
    """
    Return whether one sample counts as in the air, from its measured and predicted power.

    On the ground the motors idle far below any flight model, and current sensors drop
    out for a moment now and then, so a sample counts when its measured power is finite
    and above half the (finite, positive) prediction.

    :param measured_w: the measured power.
    :param predicted_w: the model's prediction for the same moment.
    """
    return (math.isfinite(measured_w) and math.isfinite(predicted_w) and predicted_w > 0.0
            and measured_w > AIRBORNE_FRACTION_OF_PREDICTION * predicted_w)
