"""Errors raised by the core. All subclass ValueError and say expected vs found."""


class InputError(ValueError):
    """An input to the core is not valid; the message names the quantity."""


class InertiaNotPhysicalError(InputError):
    """Inertia moments or tensor cannot belong to a real rigid body."""


class OrbitNotPhysicalError(InputError):
    """Orbit parameters do not describe a valid orbit around the central body."""


class OrbitOutOfRangeError(OrbitNotPhysicalError):
    """Extreme orbit inputs whose mean motion or period under- or overflow float64."""


class AttitudeError(InputError):
    """An attitude (angles, matrix, quaternion) is not valid."""


class EulerSingularityError(AttitudeError):
    """1-2-3 Euler angles are undefined at alpha_y = +-90 deg."""


class DurationError(InputError):
    """A time span or sampling request is not valid."""


class MassModelError(InputError):
    """A mass model (point masses, solids) is not valid."""


class MassModelPartsError(MassModelError):
    """Parts of a mass model that are no valid part: ``problems`` holds (index, kind, message) for every one,
    in the order given (core.body.mass_models.resolve_mass_model), not only the first."""

    def __init__(self, message, problems=()):
        super().__init__(message)
        self.problems = tuple(problems)


class NotTriaxialError(InputError):
    """Two principal moments are equal: the equilibria of a gyrostat are not isolated (core.gyrostat.equilibria)."""


class UnboundedScaleError(InputError):
    """The temporal interpretation needs bounded ensemble distributions; a normal scale has none."""
