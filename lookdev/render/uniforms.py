"""Writing parameter values to program uniforms: the one place a value change reaches the GPU."""

from __future__ import annotations

from typing import Any


def write_uniforms(program, decls, values: dict[str, Any]) -> None:
    """Set `u_<name>` for each declaration from `values` (falling back to the declared default).

    The driver drops uniforms a program never reads; those are skipped, not errors.
    """
    for p in decls:
        if p.uniform not in program:
            continue
        value = values.get(p.name, p.default)
        if p.kind == "color":
            value = tuple(float(v) for v in value)
        elif p.kind == "float":
            value = float(value)
        elif p.kind == "int":
            value = int(value)
        else:
            value = bool(value)
        program[p.uniform].value = value
