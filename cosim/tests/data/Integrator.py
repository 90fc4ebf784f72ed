from pythonfmu import Fmi2Causality, Fmi2Slave, Fmi2Variability, Real


class Integrator(Fmi2Slave):
    author = "harness tests"
    description = "x' = u with u held over the step (exact for a held input): x(t+h) = x(t) + h u"

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.x0 = 1.0
        self.u = 0.0
        self.x = 1.0
        self.register_variable(Real("x0", causality=Fmi2Causality.parameter, variability=Fmi2Variability.fixed))
        self.register_variable(Real("u", causality=Fmi2Causality.input))
        self.register_variable(Real("x", causality=Fmi2Causality.output))

    def exit_initialization_mode(self):
        self.x = self.x0

    def do_step(self, current_time, step_size):
        self.x = self.x + step_size * self.u
        return True
