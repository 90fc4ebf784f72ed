"""A supplier's cushion seat, written with pythonfmu (another exporter than ours), with its own
port names. It is what `transit-supplier-seat.toml` swaps in for Seat.fmu to show that a seat
from elsewhere is one instance entry and its connections.

Model: the operator mass m on a cushion k, c over the seat base (the floor), Eq 2.8 without the
suspension. The base moves on linearly with the supplied velocity over a step (first-order
hold), integrated by RK4 with 8 substeps.

Build: pythonfmu build -f harness/scenarios/supplier/CushionSeat.py -d target/fmu
"""
from pythonfmu import Fmi2Causality, Fmi2Slave, Fmi2Variability, Real


class CushionSeat(Fmi2Slave):
    author = "supplier example"
    description = "Cushion seat with seated operator: 1-DOF mass on spring and damper over a moving base"

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        # Start values: the cushion of the thesis's Table 4-1 (m_h, k_h); c from a damping ratio
        # of 0.25 (the project's seat data makes the same assumption, the thesis gives none).
        self.mass = 53.0
        self.stiffness = 22.0e3
        self.damping = 2 * 0.25 * (22.0e3 * 53.0) ** 0.5
        self.base_displacement = 0.0
        self.base_velocity = 0.0
        self.operator_displacement = 0.0
        self.operator_velocity = 0.0
        self.operator_acceleration = 0.0
        self.force_on_base = 0.0
        self._base = 0.0
        for name in ("mass", "stiffness", "damping"):
            self.register_variable(Real(name, causality=Fmi2Causality.parameter, variability=Fmi2Variability.fixed))
        self.register_variable(Real("base_displacement", causality=Fmi2Causality.input))
        self.register_variable(Real("base_velocity", causality=Fmi2Causality.input))
        for name in ("operator_displacement", "operator_velocity", "operator_acceleration", "force_on_base"):
            self.register_variable(Real(name, causality=Fmi2Causality.output))

    def _accel(self, z, v, zb, vb):
        return -(self.stiffness * (z - zb) + self.damping * (v - vb)) / self.mass

    def exit_initialization_mode(self):
        # Start at rest on the base.
        self.operator_displacement = self.base_displacement
        self.operator_velocity = self.base_velocity
        self._base = self.base_displacement
        self._outputs()

    def _outputs(self):
        z, v, zb, vb = self.operator_displacement, self.operator_velocity, self._base, self.base_velocity
        self.operator_acceleration = self._accel(z, v, zb, vb)
        # The cushion pushes the base up when compressed: +k (z - zb) is tension, so the force on
        # the base, positive up, is k (z - zb) + c (v - vb).
        self.force_on_base = self.stiffness * (z - zb) + self.damping * (v - vb)

    def do_step(self, current_time, step_size):
        n = 8
        dt = step_size / n
        z, v, vb = self.operator_displacement, self.operator_velocity, self.base_velocity
        zb0 = self._base
        for i in range(n):
            tau = i * dt
            b = lambda s: zb0 + vb * s
            k1z, k1v = v, self._accel(z, v, b(tau), vb)
            k2z, k2v = v + dt / 2 * k1v, self._accel(z + dt / 2 * k1z, v + dt / 2 * k1v, b(tau + dt / 2), vb)
            k3z, k3v = v + dt / 2 * k2v, self._accel(z + dt / 2 * k2z, v + dt / 2 * k2v, b(tau + dt / 2), vb)
            k4z, k4v = v + dt * k3v, self._accel(z + dt * k3z, v + dt * k3v, b(tau + dt), vb)
            z += dt / 6 * (k1z + 2 * k2z + 2 * k3z + k4z)
            v += dt / 6 * (k1v + 2 * k2v + 2 * k3v + k4v)
        self.operator_displacement, self.operator_velocity = z, v
        # The base position follows the held velocity, re-anchored to the next displacement set.
        self._base = zb0 + vb * step_size
        self._outputs()
        return True

    def set_real(self, vrs, values):
        super().set_real(vrs, values)
        # A newly set base displacement re-anchors the hold.
        self._base = self.base_displacement
