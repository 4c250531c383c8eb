"""The gain of tests/fmu as a PythonFMU (FMI 2.0 Co-Simulation), for the test that
an FMU whose binary embeds a Python interpreter imports and runs:

    .venv/bin/pythonfmu build -f tests/fmu/pythonfmu_gain.py -d OUTDIR   # -> OUTDIR/pythonfmu_gain.fmu

    vr  name  causality  variability  start
    0   u     input      continuous   0.0
    1   k     parameter  fixed        2.0
    2   y     output     continuous   0.0 (initial="exact")

After do_step(t, h), y is k times the u set before that step, as in the C gain;
before the first step it is its start value, 0 (the C gain has k*u there):
PythonFMU writes no <InitialUnknowns>, so a calculated output would fail
`fmpy validate`, and an exact one is what it can describe.
PythonFMU numbers the value references from 0 in the order the variables are
registered, writes no units, and gives the FMU no FMU-state functions. Its
binary needs libpython loaded with RTLD_GLOBAL in the importing process.
"""

from pythonfmu import DefaultExperiment, Fmi2Causality, Fmi2Initial, Fmi2Slave, Fmi2Variability, Real


class PythonFmuGain(Fmi2Slave):
    description = "y = k*u; after do_step(t, h), y is k times the u set before that step"
    default_experiment = DefaultExperiment(start_time=0.0, stop_time=1.0, step_size=0.01)

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        # The modelIdentifier, and so the file: pythonfmu_gain.fmu.
        self.modelName = "pythonfmu_gain"
        self.u = 0.0
        self.k = 2.0
        self.y = 0.0
        self.register_variable(Real("u", causality=Fmi2Causality.input, variability=Fmi2Variability.continuous))
        self.register_variable(Real("k", causality=Fmi2Causality.parameter, variability=Fmi2Variability.fixed))
        self.register_variable(
            Real("y", causality=Fmi2Causality.output, variability=Fmi2Variability.continuous,
                 initial=Fmi2Initial.exact)
        )

    def do_step(self, current_time, step_size):
        self.y = self.k * self.u
        return True
