"""The pipeline document as pydantic models (the configuration boundary).

Unknown keys are rejected everywhere; a component is an FMU (``fmu:``) or a
block (``block:``), discriminated by which key it has.
"""

from __future__ import annotations

import dataclasses
from typing import Annotated, Any, Literal, Union, get_type_hints

from pydantic import ConfigDict, Discriminator, Field, Tag, create_model, field_validator, model_serializer

from cosim.master.experiment import Experiment

from cosim.pipeline.report_spec import ReportSpec
from cosim.pipeline.strict import Strict


class FmuComponentSpec(Strict):
    """An FMU instance: a model under ``fmus/`` or a path to any FMI 2.0/3.0 CS or ME ``.fmu``."""

    fmu: str = Field(description="model name under fmus/ or path to a .fmu (relative to the pipeline file)")
    parameters: dict[str, Any] = Field(default_factory=dict, description="parameter values set before initialisation")
    start: dict[str, Any] = Field(default_factory=dict, description="start values of variables, of the variable's type: number, true/false, Enumeration item name or number, text (inputs listed here may stay unconnected)")
    tolerance: float | None = Field(None, gt=0, description="relative tolerance passed to this FMU's set-up (default: experiment.tolerance, else the FMU's DefaultExperiment tolerance)")
    interface: Literal["co_simulation", "model_exchange"] | None = Field(None, description="FMI interface to run: co_simulation (default when the FMU has it) or model_exchange (integrated by cosim with CVode; default when it is all the FMU has)")
    validate_: bool = Field(True, alias="validate", description="false: run an FMU whose modelDescription breaks the standard (one warning naming the first problem)")

    # `validate` would shadow BaseModel.validate, hence the alias
    model_config = ConfigDict(extra="forbid", frozen=False, populate_by_name=True)

    @model_serializer(mode="wrap")
    def _dump(self, handler: Any) -> dict[str, Any]:
        # options at their defaults are left out, so that runs which do not use them keep their ids
        doc = handler(self)
        validate = doc.pop("validate_", doc.pop("validate", True))
        if not validate:
            doc["validate"] = False
        if doc.get("tolerance") is None:
            doc.pop("tolerance", None)
        if doc.get("interface") is None:
            doc.pop("interface", None)
        return doc


class BlockComponentSpec(Strict):
    """A Python block: a registry name (``trigger.beets``) or ``package.module:Class``."""

    block: str = Field(description="registry name or package.module:Class")
    parameters: dict[str, Any] = Field(default_factory=dict, description="block parameters (see `cosim blocks NAME`)")


def _component_tag(v: Any) -> str:
    if isinstance(v, dict):
        return "fmu" if "fmu" in v else "block"
    return "fmu" if isinstance(v, FmuComponentSpec) else "block"


ComponentSpec = Annotated[
    Union[Annotated[FmuComponentSpec, Tag("fmu")], Annotated[BlockComponentSpec, Tag("block")]],
    Discriminator(_component_tag),
]


class SystemSpec(Strict):
    """Components and connections ``a.y -> b.u`` (indices: ``a.y[0]``, ``a.y[0:2]``)."""

    ssp: str | None = Field(None, description="SSP 1.0 archive (.ssp) or SystemStructure.ssd whose components, "
                            "connections and parameter bindings the system starts from (relative to the pipeline "
                            "file; expanded when the file is read, components: and connections: come on top)")
    components: dict[str, ComponentSpec] = Field(description="name -> FMU or block")
    connections: list[str] = Field(default_factory=list, description="'src.port -> dst.port' strings")

    @model_serializer(mode="wrap")
    def _dump(self, handler: Any) -> dict[str, Any]:
        # the loader expands `ssp:` away; leaving out its None keeps the run ids of YAML systems
        doc = handler(self)
        if doc.get("ssp") is None:
            doc.pop("ssp", None)
        return doc


class _ExperimentModel(Strict):
    """Time grid, recorded signals and master options of every run.

    The fields are generated from :class:`cosim.master.Experiment`, their one declaration.
    """

    # from_attributes: a resolved run carries an Experiment, which validates back as itself
    model_config = ConfigDict(extra="forbid", frozen=False, from_attributes=True)

    def to_experiment(self) -> Experiment:
        """The master's frozen :class:`~cosim.master.Experiment` with these values."""
        return Experiment(**dict(self))


def _experiment_fields() -> dict[str, Any]:
    """pydantic field definitions from the metadata of :class:`Experiment`'s fields."""
    hints = get_type_hints(Experiment)
    out: dict[str, Any] = {}
    for f in dataclasses.fields(Experiment):
        m = f.metadata
        typ: Any = hints[f.name]
        bounds = {k: m[k] for k in ("gt", "ge") if m[k] is not None}
        if m["choices"]:
            typ = Literal[m["choices"]]
        if typ == tuple[str, ...]:  # YAML writes a list; the run document keeps one
            out[f.name] = (list[str], Field(default_factory=lambda d=f.default: list(d), description=m["doc"]))
            continue
        out[f.name] = (typ, Field(... if m["required"] else f.default, description=m["doc"], **bounds))
    return out


ExperimentSpec = create_model("ExperimentSpec", __base__=_ExperimentModel, __module__=__name__,
                              **_experiment_fields())


class VariantSpec(Strict):
    """Named overrides of the base system (``beets`` / ``periodic``, with / without compensation)."""

    description: str = ""
    set: dict[str, Any] = Field(default_factory=dict, description="dotted path -> value, e.g. ctrl.K or experiment.stop")
    components: dict[str, Union[ComponentSpec, None]] = Field(
        default_factory=dict, description="components to add or replace (null removes one)")
    connections: list[str] | None = Field(None, description="replaces the connection list")
    add_connections: list[str] = Field(default_factory=list)
    remove_connections: list[str] = Field(default_factory=list)


class UniformSpec(Strict):
    uniform: tuple[float, float]


class ChoiceSpec(Strict):
    choice: list[Any]


class RandomSweepSpec(Strict):
    """``samples`` points drawn with their own ``seed``."""

    samples: int = Field(ge=1)
    seed: int = 0
    parameters: dict[str, Union[UniformSpec, ChoiceSpec]]


class SweepSpec(Strict):
    """Parameter sweep; the grid, zip and random parts combine as a product."""

    grid: dict[str, list[Any]] = Field(default_factory=dict, description="cartesian product")
    zip: dict[str, list[Any]] = Field(default_factory=dict, description="lists of equal length, taken together")
    random: RandomSweepSpec | None = None

    @field_validator("zip")
    @classmethod
    def _equal_lengths(cls, v: dict[str, list[Any]]) -> dict[str, list[Any]]:
        lengths = {k: len(x) for k, x in v.items()}
        if len(set(lengths.values())) > 1:
            raise ValueError(f"zip lists must have equal lengths, got {lengths}")
        return v


class MetricConfig(Strict):
    """One metric computed per run (see ``cosim.metrics``)."""

    name: str
    kind: str
    signal: Union[str, list[str], None] = Field(None, description="column, or columns (2-norm per sample)")
    reference: Union[str, list[str], float, None] = None
    options: dict[str, Any] = Field(default_factory=dict)


class PipelineSpec(Strict):
    """A whole pipeline file."""

    name: str = Field(pattern=r"^[A-Za-z0-9_.-]+$",
                      description="result folder name under --out: letters, digits, _ . - (not . or ..)")
    description: str = ""
    extends: str | None = Field(None, description="YAML file whose system (and experiment) this one starts from")
    system: SystemSpec | None = None
    experiment: ExperimentSpec | None = None
    variants: dict[str, VariantSpec] = Field(
        default_factory=dict, description="name -> overrides; `name: null` drops a variant inherited via extends")
    sweep: SweepSpec | None = None
    seeds: Union[int, list[int], None] = Field(None, description="count (0..n-1) or explicit list")
    seed_targets: list[str] | None = Field(None, description="components receiving the run seed; default all with a 'seed' parameter")
    metrics: list[MetricConfig] = Field(default_factory=list)
    report: ReportSpec = Field(default_factory=ReportSpec)

    @field_validator("name")
    @classmethod
    def _plain_folder(cls, v: str) -> str:
        # the name is a folder under --out: `.` and `..` would put results in or above it
        if set(v) == {"."}:
            raise ValueError(f"'{v}' is not a folder name (results go to OUT/<name>/)")
        return v

    @field_validator("seeds", mode="before")
    @classmethod
    def _seeds(cls, v: Any) -> Any:
        # checked before the union, so that one message says what seeds may be (no `seeds.int`)
        if v is None:
            return v
        if isinstance(v, int) and not isinstance(v, bool):
            if v < 1:
                raise ValueError(f"a count of seeds must be 1 or more, got {v}")
            return v
        if isinstance(v, list) and v and all(isinstance(x, int) and not isinstance(x, bool) for x in v):
            return v
        raise ValueError(f"must be a count (1 or more) or a non-empty list of integers, got {v!r}")
