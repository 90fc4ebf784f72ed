from pythonfmu import Fmi2Causality, Fmi2Slave, Real


class NeedsPackage(Fmi2Slave):
    author = "harness tests"
    description = "imports a package the embedded Python cannot see: fmi2Instantiate fails"

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.y = 0.0
        self.register_variable(Real("y", causality=Fmi2Causality.output))
        # pythonfmu build instantiates the class as "dummyInstance" to write the model
        # description; every other instantiation needs the (absent) package, as a supplier's
        # FMU needs numpy or scipy from a venv the importing process does not see.
        if kwargs.get("instance_name") != "dummyInstance":
            import harness_test_package_that_is_not_installed  # noqa: F401

    def do_step(self, current_time, step_size):
        return True
