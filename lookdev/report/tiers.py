"""The report's image-based-lighting tiers: the Pareto front of each family (error against cost) and the "which
tier to pick" tables (catalogue.GROUPS), from the report dictionary built by `lookdev.report.run`. Nothing here
measures anything."""

from __future__ import annotations

from . import catalogue, output


def _error(result: dict, key: str, kind: str):
    grid = {r["key"]: r for r in result["errors"]["grid"]["rows"]}
    images = {r["key"]: r for r in result["errors"]["images"]["rows"]}
    if kind == "direct":
        return grid[key]["rms_rel"] if key in grid else None
    return images[key]["rms_rel_corrected_mean"] if key in images else None


def family_points(result: dict) -> dict[str, list[dict]]:
    """Per family, each row that has a cost and an error: {"key", "label", "time" (pass ratio), "error"
    (direct: grid RMS; IBL: noise-corrected image RMS, mean over environments)}."""
    aliases = result["aliases"]
    cases = {c["key"]: c for c in result["timing"]["cases"]}
    families: dict[str, list] = {}
    for a in catalogue.ALL:
        if a.key not in aliases or aliases[a.key] not in cases:
            continue
        e = _error(result, a.key, a.kind)
        if e is None:
            continue
        families.setdefault(a.family, []).append({"key": a.key, "label": a.label,
                                                  "time": cases[aliases[a.key]].get("ratio"), "error": e})
    return families


def pareto_keys(result: dict) -> set[str]:
    """The rows on their family's Pareto front of (pass ratio, error): no row of the family is both cheaper and
    more accurate (output.pareto_front; the reference row, error 0, is on it)."""
    out = set()
    for points in family_points(result).values():
        pts = [(p["time"] if p["time"] is not None else float("nan"),
                p["error"] if p["error"] is not None else float("nan")) for p in points]
        out |= {points[i]["key"] for i in output.pareto_front(pts)}
    return out


def env_cell(per_env: dict) -> str:
    """An image error: the noise-corrected RMS, or that it is within the Monte Carlo noise (errors.WITHIN_NOISE)."""
    if per_env.get("within_noise"):
        return f"within noise ({output.pct(per_env['noise_rel'])})"
    return output.pct(per_env["rms_rel_corrected"])


def tier_tables(result: dict) -> list[str]:
    """Markdown: per IBL tier group (catalogue.GROUPS), one line per tier: its cost (pass ratio in the IBL scene),
    its error per family (noise-corrected image RMS, mean over the environments, and the worst one), the largest
    error beyond the reference's noise, the largest Monte Carlo noise, and the families where it is on the
    Pareto front."""
    pct = output.pct
    images = {r["key"]: r for r in result["errors"]["images"]["rows"]}
    cases = {c["key"]: c for c in result["timing"]["cases"]}
    aliases = result["aliases"]
    front = pareto_keys(result)
    envs = result["settings"]["image_environments"]
    lines = []
    for group in catalogue.GROUPS:
        rows = [a for a in catalogue.ALL if a.group == group and a.key in images]
        if not rows:
            continue
        families = list(dict.fromkeys(a.family for a in rows))
        tiers = list(dict.fromkeys(a.tier for a in rows))
        short = {f: (f.split(", ", 1)[1] if ", " in f else "yes") for f in families}
        table = []
        for tier in tiers:
            members = {a.family: a for a in rows if a.tier == tier}
            first = next(iter(members.values()))
            case = cases.get(aliases.get(first.key, ""))
            cells, worst_max, noise, on = [], 0.0, 0.0, []
            for f in families:
                a = members.get(f)
                im = images.get(a.key) if a else None
                if not im or not im["per_env"]:
                    cells.append("-")
                    continue
                per = [im["per_env"][e] for e in envs if e in im["per_env"]]
                worst = max(zip(per, envs), key=lambda x: x[0]["rms_rel_corrected"])
                within = all(v.get("within_noise") for v in per)
                cells.append(f"within noise ({pct(max(v['noise_rel'] for v in per))})" if within else
                             f"{pct(im['rms_rel_corrected_mean'])} ({worst[1]} {pct(worst[0]['rms_rel_corrected'])})")
                worst_max = max(worst_max, im.get("max_rel_corrected_max", im["max_rel_max"]))
                noise = max(noise, max(v["noise_rel"] for v in per))
                if a.key in front:
                    on.append(short[f])
            table.append([tier, output.num(case.get("ratio")) if case else "-", *cells, pct(worst_max, 1),
                          pct(noise), ", ".join(on) if on else ""])
        heads = [f"error, {short[f]}" if len(families) > 1 else "error" for f in families]
        lines += [f"**{group}** ({families[0] if len(families) == 1 else '; '.join(families)}; reference: "
                  f"`{rows[0].reference}`)", "",
                  output.table(["tier", "cost", *[h + " (worst env)" for h in heads], "max beyond noise",
                                "MC noise", "Pareto front" + (" at" if len(families) > 1 else "")], table), ""]
    return lines
