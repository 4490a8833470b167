"""
The managed variant of the node: ``power_estimator --ros-args -p lifecycle:=true``.

rclpy's lifecycle node (:class:`rclpy.lifecycle.LifecycleNodeMixin`) over the same node
(:class:`.node.PowerEstimatorNode`), for systems that bring nodes up through a lifecycle
manager (Nav2's, say):

- **unconfigured**: the parameters are declared and may be set; nothing is subscribed,
  published or built;
- **configure**: the estimator is built from the parameters as they are then (a bad
  value fails the transition, with the reason logged), and the topics, the service and
  the timers are made; every publisher is a lifecycle publisher;
- **activate** / **deactivate**: the publishers (outputs and ``/diagnostics``) publish
  only while active; the inputs go on feeding the estimator, so that it is warm when
  activated again;
- **cleanup** and **shutdown**: the learned file is written (``learning.output_file``),
  and everything configure made is destroyed.
"""

from typing import Any, List, Sequence, Set

from rclpy.lifecycle import LifecycleNodeMixin, LifecycleState, TransitionCallbackReturn

from .node import PowerEstimatorNode
from ..core.errors import ParameterError


class ManagedPowerEstimatorNode(LifecycleNodeMixin, PowerEstimatorNode):
    """The power estimator as a managed (lifecycle) node."""

    def __init__(self, *, parameter_files: Sequence[str] = (), **kwargs: Any) -> None:
        """Declare the parameters; build nothing until configure (see the module)."""
        PowerEstimatorNode.__init__(self, parameter_files=parameter_files, start=False,
                                    **kwargs)
        LifecycleNodeMixin.__init__(self)
        self._managed = True  # publishers made from now on are lifecycle publishers
        self._made: List[Set[Any]] = []

    def create_publisher(self, *args: Any, **kwargs: Any) -> Any:
        """Return a lifecycle publisher once the node is made (rclpy's own before)."""
        if getattr(self, '_managed', False):
            return self.create_lifecycle_publisher(*args, **kwargs)
        return super().create_publisher(*args, **kwargs)

    def _entities(self) -> List[Set[Any]]:
        return [set(self.publishers), set(self.subscriptions), set(self.timers),
                set(self.services), set(self.clients)]

    def on_configure(self, state: LifecycleState) -> TransitionCallbackReturn:
        """Build the estimator from the parameters now, and connect the topics."""
        before = self._entities()
        try:
            self.bring_up()
        except ParameterError as error:
            self.get_logger().error(f'configure: {error}')
            self._made = [now - then for now, then in zip(self._entities(), before)]
            self._destroy_made()
            return TransitionCallbackReturn.FAILURE
        self._made = [now - then for now, then in zip(self._entities(), before)]
        return super().on_configure(state)

    def on_cleanup(self, state: LifecycleState) -> TransitionCallbackReturn:
        """Write the learned file, and destroy what configure made."""
        self._bring_down()
        return super().on_cleanup(state)

    def on_shutdown(self, state: LifecycleState) -> TransitionCallbackReturn:
        """Write the learned file, and destroy what configure made (if it was)."""
        self._bring_down()
        return super().on_shutdown(state)

    def _bring_down(self) -> None:
        if not self.is_up:
            return
        self.save_learned_at_shutdown()
        self._missions.shutdown()
        self._destroy_made()
        self._up = False

    def _destroy_made(self) -> None:
        publishers, subscriptions, timers, services, clients = self._made or [set()] * 5
        for timer in timers:
            self.destroy_timer(timer)
        for subscription in subscriptions:
            self.destroy_subscription(subscription)
        for publisher in publishers:
            self.destroy_lifecycle_publisher(publisher)
        for service in services:
            self.destroy_service(service)
        for client in clients:
            self.destroy_client(client)
        self._made = []
