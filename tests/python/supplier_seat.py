"""A supplier's operator seat, written independently of the project's Rust seat (fmu-seat) from
the seat equations of the thesis (Eq 2.8 without friction and end stops), packaged with pythonfmu
(another exporter than ours). Its names deliberately differ from Seat.fmu's, so that swapping it
in is a variable mapping in the system file:

    ours (Seat.fmu)        supplier (SupplierSeat.fmu)
    floor.z, floor.v       base_z, base_v           seat base = operator-station floor (m, m/s)
    seat.force             F_floor                  force of the seat on the floor, N, positive up
    operator.a, .z         a_occupant, z_occupant   seated operator (m/s2, m)
    suspension.travel      travel                   pan minus base (m)

Model (dynamic deviations about static equilibrium, up positive):
- suspended = 0, cushion only: the occupant m_occ sits on the cushion (k_c, c_c) on a pan that
  moves with the base; F_floor = k_c (z_occ - z_b) + c_c (v_occ - v_b). The pan's mass moves with
  the floor and belongs to the floor's owner.
- suspended = 1, linear suspension seat: the pan m_pan on (k_susp, c_susp) over the base, the
  occupant on the cushion over the pan; F_floor = k_susp (z_pan - z_b) + c_susp (v_pan - v_b).
Between communication points the base moves with the velocity it was given (first-order hold
z_b(t) = base_z + base_v (t - t_n)); each doStep is integrated by fixed-step RK4 with `substeps`
sub-steps. It starts at rest on the base.

Build: pythonfmu build -f tests/python/supplier_seat.py -d <dir>   (makes <dir>/SupplierSeat.fmu)
"""
from pythonfmu import Fmi2Causality, Fmi2Slave, Fmi2Variability, Integer, Real


class SupplierSeat(Fmi2Slave):
    author = "supplier example (interop test)"
    description = "Operator seat, cushion only or linear suspension, RK4; supplier names"

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        # The supplier's own catalogue values (a softer seat than the project's defaults).
        self.suspended = 1
        self.m_occ = 60.0
        self.m_pan = 12.0
        self.k_c = 30.0e3
        self.c_c = 600.0
        self.k_susp = 2.9e3
        self.c_susp = 360.0
        self.substeps = 10
        self.base_z = 0.0
        self.base_v = 0.0
        self.F_floor = 0.0
        self.a_occupant = 0.0
        self.z_occupant = 0.0
        self.travel = 0.0
        self._y = [0.0, 0.0, 0.0, 0.0]  # z_pan, v_pan, z_occ, v_occ
        self._zb = 0.0
        self.register_variable(Integer("suspended", causality=Fmi2Causality.parameter, variability=Fmi2Variability.fixed, description="0 cushion only, 1 linear suspension"))
        for name, what in [("m_occ", "occupant mass on the seat, kg"), ("m_pan", "seat pan (suspended) mass, kg"),
                           ("k_c", "cushion stiffness, N/m"), ("c_c", "cushion damping, N s/m"),
                           ("k_susp", "suspension stiffness, N/m"), ("c_susp", "suspension damping, N s/m")]:
            self.register_variable(Real(name, causality=Fmi2Causality.parameter, variability=Fmi2Variability.fixed, description=what))
        self.register_variable(Integer("substeps", causality=Fmi2Causality.parameter, variability=Fmi2Variability.fixed, description="RK4 sub-steps per doStep"))
        self.register_variable(Real("base_z", causality=Fmi2Causality.input, description="seat base displacement, m"))
        self.register_variable(Real("base_v", causality=Fmi2Causality.input, description="seat base velocity, m/s"))
        for name, what in [("F_floor", "force on the floor, N, up"), ("a_occupant", "occupant acceleration, m/s2"),
                           ("z_occupant", "occupant displacement, m"), ("travel", "suspension travel, m")]:
            self.register_variable(Real(name, causality=Fmi2Causality.output, description=what))

    def _check(self):
        if self.suspended not in (0, 1):
            raise ValueError(f"suspended = {self.suspended} must be 0 or 1")
        for name in ("m_occ", "m_pan", "k_c", "k_susp"):
            if not getattr(self, name) > 0.0:
                raise ValueError(f"{name} = {getattr(self, name)} must be > 0")
        for name in ("c_c", "c_susp"):
            if not getattr(self, name) >= 0.0:
                raise ValueError(f"{name} = {getattr(self, name)} must be >= 0")
        if not self.substeps >= 1:
            raise ValueError(f"substeps = {self.substeps} must be >= 1")

    def _rates(self, y, zb, vb):
        z_p, v_p, z_o, v_o = y
        if self.suspended == 0:
            # The pan is the base.
            z_p, v_p = zb, vb
        f_cushion = self.k_c * (z_o - z_p) + self.c_c * (v_o - v_p)  # tension of the cushion
        a_o = -f_cushion / self.m_occ
        if self.suspended == 0:
            return [vb, 0.0, v_o, a_o]
        f_susp = self.k_susp * (z_p - zb) + self.c_susp * (v_p - vb)
        a_p = (-f_susp + f_cushion) / self.m_pan
        return [v_p, a_p, v_o, a_o]

    def _outputs(self, zb, vb):
        y = self._y
        if self.suspended == 0:
            y[0], y[1] = zb, vb
        rates = self._rates(y, zb, vb)
        self.a_occupant = rates[3]
        self.z_occupant = y[2]
        self.travel = y[0] - zb
        if self.suspended == 0:
            self.F_floor = self.k_c * (y[2] - zb) + self.c_c * (y[3] - vb)
        else:
            self.F_floor = self.k_susp * (y[0] - zb) + self.c_susp * (y[1] - vb)

    def exit_initialization_mode(self):
        self._check()
        self._zb = self.base_z
        self._y = [self.base_z, self.base_v, self.base_z, self.base_v]
        self._outputs(self.base_z, self.base_v)

    def do_step(self, current_time, step_size):
        n = int(self.substeps)
        dt = step_size / n
        zb0, vb = self.base_z, self.base_v
        y = list(self._y)
        for i in range(n):
            t0 = i * dt
            zb = lambda s: zb0 + vb * s
            k1 = self._rates(y, zb(t0), vb)
            k2 = self._rates([y[j] + dt / 2 * k1[j] for j in range(4)], zb(t0 + dt / 2), vb)
            k3 = self._rates([y[j] + dt / 2 * k2[j] for j in range(4)], zb(t0 + dt / 2), vb)
            k4 = self._rates([y[j] + dt * k3[j] for j in range(4)], zb(t0 + dt), vb)
            y = [y[j] + dt / 6 * (k1[j] + 2 * k2[j] + 2 * k3[j] + k4[j]) for j in range(4)]
        self._y = y
        # The base has moved on with the held velocity; outputs belong to the end of the step.
        self.base_z = zb0 + vb * step_size
        self._outputs(self.base_z, vb)
        return True
