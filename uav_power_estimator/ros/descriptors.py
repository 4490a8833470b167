"""Each parameter of the table as ROS 2 declares it: its type and ParameterDescriptor."""

from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor
from rclpy.parameter import Parameter

from ..core.parameters import ParameterSpec

#: The ROS 2 parameter type of each kind in the table.
PARAMETER_TYPES = {int: Parameter.Type.INTEGER, float: Parameter.Type.DOUBLE,
                   str: Parameter.Type.STRING, bool: Parameter.Type.BOOL}


def descriptor_for(spec: ParameterSpec) -> ParameterDescriptor:
    """Return the ParameterDescriptor of one parameter: description, unit, range."""
    unit = f' [{spec.unit}]' if spec.unit else ''
    default = 'required' if spec.required else f'default {spec.default!r}'
    descriptor = ParameterDescriptor(
        name=spec.name, type=PARAMETER_TYPES[spec.kind].value,
        description=f'{spec.description}{unit} ({default})',
        read_only=spec.read_only)
    if spec.choices:
        descriptor.additional_constraints = f'one of: {", ".join(spec.choices)}'
    if spec.kind is float and spec.minimum is not None and spec.maximum is not None:
        descriptor.floating_point_range = [FloatingPointRange(
            from_value=float(spec.minimum), to_value=float(spec.maximum), step=0.0)]
        if spec.exclusive_minimum:
            descriptor.additional_constraints = f'> {spec.minimum:g}'
    if spec.kind is int and spec.minimum is not None and spec.maximum is not None:
        descriptor.integer_range = [IntegerRange(
            from_value=int(spec.minimum), to_value=int(spec.maximum), step=1)]
    return descriptor
