"""Thin access layer over an instantiated FlexibleJointPlant FMU2Slave, by variable name."""

from instances import Instance

STATE = ("theta1", "omega1", "theta2", "omega2")
XI = ("xi1", "xi2", "xi3", "xi4")
OUTPUTS = STATE + XI + ("d",)


class Plant(Instance):
    """The plant's variables are all Real: set(**values) is one fmi2SetReal."""

    def set(self, **values):
        self.fmu.setReal([self.vr[n] for n in values], list(values.values()))

    def initialize(self, start_time=0.0, **start_values):
        self.fmu.setupExperiment(startTime=start_time)
        if start_values:
            self.set(**start_values)
        self.fmu.enterInitializationMode()
        self.fmu.exitInitializationMode()

    def step(self, t, h):
        self.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=h)
