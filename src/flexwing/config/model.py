"""The whole configuration, :class:`Config`: its sections and the domain objects it builds."""

from __future__ import annotations

from pydantic import model_validator

from .. import flapping as fl
from ..forces.damping import DampingModel
from ..forces.loads import Gravity
from ..integrators import Integrator
from ..limits import samples_problem
from ..wing import PointMass, WingModel
from .aero import AeroSection
from .damping import DampingSection
from .errors import ConfigError
from .flapping import FlappingSection
from .fields import _Section
from .simulation import SimulationSection
from .toml import dumps_toml
from .wing import (GravitySection, MaterialSection, MeshSection, PointMassSection,
                   SectionSection, WingSection)


class Config(_Section):
    """A complete model: Table 1 data, mesh, flapping program and simulation settings."""

    name: str = "custom"
    description: str = ""
    wing: WingSection = WingSection()
    section: SectionSection = SectionSection()
    material: MaterialSection = MaterialSection()
    mesh: MeshSection = MeshSection()
    flapping: FlappingSection = FlappingSection(frequency_ratio=0.2)
    simulation: SimulationSection = SimulationSection()
    gravity: GravitySection = GravitySection()
    point_masses: tuple[PointMassSection, ...] = ()
    damping: DampingSection = DampingSection()
    aero: AeroSection = AeroSection()

    @model_validator(mode="after")
    def _representable(self):
        """The scales of the element matrices must be ordinary doubles: values far from a real
        wing (a length of 1e-300 m, an area of 1e300 m^2) overflow or underflow them, and the
        modal analysis or the run would fail without saying which value is wrong."""
        w, s, m = self.wing, self.section, self.material
        length = w.outer_length / self.mesh.elements
        given = {"wing.outer_length": w.outer_length, "mesh.elements": self.mesh.elements,
                 "section.area": s.area, "section.inertia": s.inertia,
                 "material.youngs_modulus": m.youngs_modulus, "material.density": m.density}
        scales = [("the element length L_o / n_e [m]", length, ("wing.outer_length",
                                                               "mesh.elements"))]
        for tip, area, inertia in (("", s.area, s.inertia),
                                   ("_tip", s.area_tip or s.area, s.inertia_tip or s.inertia)):
            if tip:
                given.update({"section.area_tip": area, "section.inertia_tip": inertia})
            ea, ei, rho_a = m.youngs_modulus * area, m.youngs_modulus * inertia, m.density * area
            scales += [
                ("E A / l [N/m]", ea / length, ("material.youngs_modulus", f"section.area{tip}",
                                                "wing.outer_length")),
                ("E I / l^3 [N/m]", ei / length / length / length,
                 ("material.youngs_modulus", f"section.inertia{tip}", "wing.outer_length")),
                ("rho A l [kg]", rho_a * length, ("material.density", f"section.area{tip}",
                                                  "wing.outer_length")),
                ("E I / (rho A l^4) [1/s^2]", ei / rho_a / length / length / length / length,
                 ("material.youngs_modulus", f"section.inertia{tip}", "material.density",
                  f"section.area{tip}", "wing.outer_length")),
                ("E A / (rho A l^2) [1/s^2]", ea / rho_a / length / length,
                 ("material.youngs_modulus", "material.density", "wing.outer_length")),
            ]
        for what, value, fields in scales:
            if not 1e-100 <= value <= 1e100:
                values = ", ".join(f"{f} = {given[f]!r}" for f in dict.fromkeys(fields))
                raise ValueError(
                    f"{values}: {what} = {value:.3g} is far outside the range of a real wing "
                    "(1e-100 to 1e100); give the values in SI units (m, m^2, m^4, Pa, kg/m^3)"
                )
        return self

    # -- builders of the domain objects
    def wing_model(self) -> WingModel:
        return WingModel(
            inner_length=self.wing.inner_length,
            outer_length=self.wing.outer_length,
            area=self.section.area,
            inertia=self.section.inertia,
            youngs_modulus=self.material.youngs_modulus,
            density=self.material.density,
            elements=self.mesh.elements,
            elastic=self.simulation.elastic,
            area_tip=self.section.area_tip,
            inertia_tip=self.section.inertia_tip,
            point_masses=tuple(
                PointMass(p.position, p.mass, p.rotary_inertia) for p in self.point_masses
            ),
            inner_mass=self.wing.inner_mass,
            inner_inertia=self.wing.inner_inertia,
            inner_center=self.wing.inner_center,
        )

    def damping_model(self, modes=None) -> DampingModel:
        """The resolved damping; ratios are matched at f1, f2 of ``modes`` (the modal
        analysis of the wing's own mesh; computed here if not given)."""
        if self.damping.model == "none":
            return DampingModel()
        if modes is None:
            from ..modal import modal_analysis

            modes = modal_analysis(self.wing_model())
        f = modes.bending(2)
        try:
            return self.damping.resolve(float(f[0]), float(f[-1]))
        except ValueError as exc:
            raise ConfigError(str(exc)) from None

    def gravity_field(self) -> Gravity:
        return Gravity(self.gravity.acceleration, self.gravity.direction)

    # -- the flapping program: the strategy's (flexwing.config.flapping)
    def flapping_frequency(self, f1: float | None = None) -> float:
        """f_F in Hz; a ratio is to f_1 of the model's own mesh (computed if not given).

        A composed program: its highest harmonic frequency; 0.0 where the program has no
        harmonic (a table, or a composition without one): no flapping period is defined."""
        return self.flapping.strategy_type.frequency(self, f1)

    def flapping_amplitude(self) -> float:
        """a_F in rad (Eq. 36's scale): the amplitude of HF, SHF, RF; the largest harmonic
        amplitude given as an angle of a composed program; 0.0 where there is none (a table;
        CRF, whose servo decides it during the run)."""
        return self.flapping.strategy_type.amplitude(self.flapping)

    def program(self, f1: float | None = None) -> fl.Program:
        return self.flapping.strategy_type.program(self, f1)

    def end_time(self, f1: float | None = None) -> float:
        """``simulation.t_end`` or the default: ramp + 5 cycles; RF: flapping stop + 2 s.

        A composed program: its stop + 2 s if every term ramps down, else its last ramp + 5
        cycles of its slowest harmonic; a table (or a composition with neither) has no
        default (see :meth:`default_end_undefined`). CRF with ``flapping.cycles``: that many
        cycles at the start frequency, whatever ``simulation.t_end``."""
        strategy = self.flapping.strategy_type
        fixed = strategy.fixed_end(self, f1)
        if fixed is not None:
            return fixed
        if self.simulation.t_end is not None:
            return self.simulation.t_end
        why = self.default_end_undefined()
        if why:
            raise ConfigError(why)
        return strategy.default_end(self, f1)

    def default_end_undefined(self) -> str | None:
        """Why this program has no default end time (None if it has one)."""
        return self.flapping.strategy_type.end_undefined(self.flapping)

    @model_validator(mode="after")
    def _end_defined(self):
        if self.simulation.t_end is None:
            why = self.default_end_undefined()
            if why:
                raise ValueError(why)
        return self

    @model_validator(mode="after")
    def _result_fits(self):
        """The samples of a given ``simulation.t_end`` fit the memory (:mod:`flexwing.limits`);
        a default end time is checked by :func:`flexwing.simulation.prepare`."""
        if self.simulation.t_end is not None and not (
                self.flapping.strategy == "CRF" and self.flapping.cycles is not None):
            why = self.samples_problem(self.simulation.t_end)
            if why:
                raise ValueError(why)
        return self

    def samples_problem(self, t_end: float) -> str | None:
        """Why a run to ``t_end`` has too many samples for its size (None: it fits)."""
        strips = self.aero.strips if self.aero.model != "none" else 0
        return samples_problem(t_end / self.simulation.output_interval + 1,
                               self.mesh.elements, strips)

    @model_validator(mode="after")
    def _suits_the_strategy(self):
        """What the strategy needs of the other sections (CRF: damping, a straight start)."""
        self.flapping.strategy_type.check_config(self)
        return self

    def servo(self):
        """The :class:`~flexwing.servo.ResonantServo` of a CRF ``[flapping]`` section
        (its defaults where a key is not given)."""
        return self.flapping.strategy_type.servo(self.flapping)

    def integrator(self) -> Integrator:
        s = self.simulation
        try:
            return Integrator.create(s.integrator, dt=s.dt, rtol=s.rtol, atol=s.atol)
        except TypeError:
            given = {k: v for k, v in (("dt", s.dt), ("rtol", s.rtol), ("atol", s.atol)) if v}
            raise ConfigError(
                f"simulation.integrator = {s.integrator!r} does not take {sorted(given)}"
            ) from None

    def to_toml(self) -> str:
        return dumps_toml(self.model_dump(exclude_none=True))

