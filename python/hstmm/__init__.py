"""hstmm: hierarchical spatio-temporal morphable models of motion capture, from Python.

Read motion files into numpy, find a template's movement primitives in performances, morph
prototypes primitive by primitive, and estimate where performances lie between prototypes::

    import hstmm
    sad, happy = hstmm.read("walk_sad.bvh"), hstmm.read("walk_happy.bvh")
    result = hstmm.morph([sad, happy], [0.3, 0.7])
    result["motion"].positions.shape          # (frames, points, 3), metres
    hstmm.segment("template.trc", [(0, 480), (480, 816)], ["RFIN-RSHO"], ["take.trc"])

Every function takes files (paths) or `Motion` objects (read, or built from numpy with
`Motion(positions, names, rate)`), runs the same code as the `hstmm` command line in-process,
and returns plain Python data shaped like that command's JSON (see docs/cli.md). Errors raise
`HstmmError` carrying the command's message. The GIL is released while the work runs.
"""

from __future__ import annotations

import json
import os
from typing import Any, Iterable, Sequence, Union

from ._hstmm import MEMORY_PREFIX, HstmmError, Motion, read, run_command

__all__ = ["Motion", "HstmmError", "read", "segment", "morph", "estimate", "run"]

Source = Union[str, "os.PathLike[str]", Motion]
Cuts = Sequence[Sequence[int]]


class _Inputs:
    """The command-line names of files and in-memory motions."""

    def __init__(self) -> None:
        self.motions: list[Motion] = []

    def name(self, source: Source) -> str:
        if isinstance(source, Motion):
            self.motions.append(source)
            return f"{MEMORY_PREFIX}{len(self.motions) - 1}"
        if isinstance(source, (str, os.PathLike)):
            return os.fspath(source)
        raise TypeError(f"expected a path or an hstmm.Motion, got {type(source).__name__}")


def _cuts(cuts: Cuts) -> str:
    return ";".join(f"{int(s)},{int(e)}" for s, e in cuts)


def _numbers(values: Iterable[float]) -> str:
    return ",".join(repr(float(v)) for v in values)


def _weights(weights: Union[Sequence[float], Sequence[Sequence[float]]]) -> str:
    if len(weights) > 0 and isinstance(weights[0], (list, tuple)):
        return ";".join(_numbers(w) for w in weights)  # type: ignore[arg-type]
    return _numbers(weights)  # type: ignore[arg-type]


def _options(options: dict[str, Any]) -> list[str]:
    """Keyword options as command-line options: `min_confidence=0.3` is `--min-confidence 0.3`,
    `True` a flag, `False` and `None` left out, a list of numbers or names joined by commas."""
    args: list[str] = []
    for key, value in options.items():
        flag = "--" + key.replace("_", "-")
        if value is None or value is False:
            continue
        if value is True:
            args.append(flag)
        elif isinstance(value, (list, tuple)):
            args += [flag, ",".join(str(v) for v in value)]
        else:
            args += [flag, str(value)]
    return args


def run(args: Sequence[str], inputs: Sequence[Motion] = ()) -> tuple[list[Any], list[str], list[tuple[str, Motion]]]:
    """Runs an `hstmm` command line in-process (without the program name): `memory:N` in place
    of a file names `inputs[N]`. Returns what it printed (each line parsed as JSON where it is
    JSON), its notes (what it would say on stderr) and the motions it wrote with their names."""
    lines, notes, results = run_command([str(a) for a in args], list(inputs))
    parsed: list[Any] = []
    for line in lines:
        try:
            parsed.append(json.loads(line))
        except ValueError:
            parsed.append(line)
    return parsed, notes, results


def segment(
    template: Source,
    cuts: Cuts,
    points: Sequence[str],
    sequences: Sequence[Source],
    *,
    all: bool = False,
    **options: Any,
) -> list[dict[str, Any]]:
    """Finds the template's primitives (hand-cut as inclusive frame ranges `cuts`) in each
    sequence, comparing the characteristic points `points` (names, or "A-B" for A relative to
    B), as `hstmm segment ... --jsonl` (section 2.2 of the paper).

    Returns one dict per sequence: its segments, boundaries with confidences and alternatives
    (or, for a sequence that could not be segmented, `{"file", "error"}`). With `all=True`, every
    occurrence in long recordings (`segment --all`): per recording its occurrences and unmatched
    spans. Other options as on the command line: `learn=True`, `jobs=2`, `min_confidence=0.5`,
    `warp_penalty=0.1`, ...
    """
    inputs = _Inputs()
    args = ["segment", inputs.name(template), "--cuts", _cuts(cuts), "--points", ",".join(points)]
    args += [inputs.name(s) for s in sequences]
    if all:
        args.append("--all")
    args += ["--jsonl"] + _options(options)
    parsed, _, _ = run(args, inputs.motions)
    return parsed


def morph(
    prototypes: Sequence[Source],
    weights: Union[Sequence[float], Sequence[Sequence[float]]],
    *,
    cuts: Union[Sequence[Cuts], None] = None,
    order: Union[Sequence[int], None] = None,
    lam: Union[float, None] = None,
    out: Union[str, "os.PathLike[str]", None] = None,
    **options: Any,
) -> dict[str, Any]:
    """Morphs the prototypes with `weights` (one list for all primitives, or one per primitive),
    as `hstmm morph ... --json` (sections 2.3-2.4): whole takes (walks cut into cycles), or with
    `cuts` (one list of inclusive frame ranges per prototype) primitive by primitive, concatenated
    in `order`. `lam` is the normalised λ of eq. 6.

    Returns the command's JSON summary (frames, boundaries, quality, ...) with `"motion"`: the
    result as a `Motion`. `out` also writes it (.trc, .csv, .bvh, .gltf, .glb). Other options as
    on the command line: `align=True` or `no_align=True` (by default only bodies that travel are
    aligned; the summary's `alignment_reason` says why), `contacts="off"`, `cycles="off"`, `rigid_edges=True`,
    `start="0,0,90"`, ...
    """
    inputs = _Inputs()
    args = ["morph"] + [inputs.name(p) for p in prototypes] + ["--weights", _weights(weights)]
    for c in cuts or ():
        args += ["--cuts", _cuts(c)]
    if order is not None:
        args += ["--order", ",".join(str(int(k)) for k in order)]
    if lam is not None:
        args += ["--lambda", repr(float(lam))]
    args += ["--out", os.fspath(out) if out is not None else f"{MEMORY_PREFIX}result", "--json"]
    args += _options(options)
    parsed, _, results = run(args, inputs.motions)
    summary: dict[str, Any] = parsed[0]
    summary["motion"] = results[0][1]
    return summary


def estimate(
    prototypes: Sequence[Source],
    performances: Sequence[Source],
    *,
    cuts: Union[Sequence[Cuts], None] = None,
    labels: Union[Sequence[Any], None] = None,
    **options: Any,
) -> list[dict[str, Any]]:
    """Estimates where each performance lies between the prototypes, primitive by primitive
    (analysis by synthesis), as `hstmm estimate ... --jsonl`: the weights, the label (nearest
    prototype, or `labels` interpolated), the residual and the segmentation used. `cuts`: one list
    of inclusive frame ranges per prototype (else whole takes; walks cycle by cycle). Other options
    as on the command line: `points=["RFIN-RSHO"]`, `convex=True`, `label_by="weights"`, ...
    """
    inputs = _Inputs()
    args = ["estimate"] + [inputs.name(p) for p in prototypes]
    args += [inputs.name(p) for p in performances]
    args += ["--prototypes", str(len(prototypes))]
    for c in cuts or ():
        args += ["--cuts", _cuts(c)]
    if labels is not None:
        args += ["--labels", ",".join(str(v) for v in labels)]
    args += ["--jsonl"] + _options(options)
    parsed, _, _ = run(args, inputs.motions)
    return parsed
