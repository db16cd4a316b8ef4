"""The wires' own modes (`sus modes --violin`): a rich table and the JSON contract."""

from __future__ import annotations


def violin_dict(rows: list[dict], fmax: float) -> dict:
    """`sus modes --violin --json`, key "violin": per wire copy, its modes with both clamps held."""
    return {"fmax": fmax, "wires": rows}


def _same_modes(a: dict, b: dict) -> bool:
    if len(a["modes"]) != len(b["modes"]):
        return False
    return all(x["kind"] == y["kind"] and x["number"] == y["number"] and
               abs(x["frequency"] - y["frequency"]) <= 1e-9 * x["frequency"] for x, y in zip(a["modes"], b["modes"]))


def violin_table(model, rows: list[dict], fmax: float):
    """One table: copies of a wire with the same modes share their rows (the first copy's directions)."""
    from rich.table import Table

    table = Table(title=f"Wire modes of {model.name} up to {fmax:g} Hz (both clamps held)",
                  caption="violin: transverse, direction of the displacement (model axes, first copy); "
                          "dilution = 1 / bending energy fraction")
    for name in ("wire", "kind", "n", "direction", "f (Hz)", "Q", "dilution"):
        table.add_column(name, justify="right" if name in ("n", "f (Hz)", "Q", "dilution") else "left")
    groups: list[list[dict]] = []
    for row in rows:
        for group in groups:
            if group[0]["group"] == row["group"] and _same_modes(group[0], row):
                group.append(row)
                break
        else:
            groups.append([row])
    for group in groups:
        first = group[0]
        label = first["wire"] if len(group) == 1 else f"{first['group'].removeprefix('wire ')} ×{len(group)}"
        if not first["modes"]:
            table.add_row(label, "–", "", "", f"none below {fmax:g}", "", "")
        for k, mode in enumerate(first["modes"]):
            dilution = 1 / mode["bending_fraction"] if mode["bending_fraction"] else None
            table.add_row(label if k == 0 else "", mode["kind"], str(mode["number"]), mode["direction"] or "–",
                          f"{mode['frequency']:.6g}", f"{mode['q']:.3g}" if mode["q"] else "–",
                          f"{dilution:.3g}" if dilution else "–")
        table.add_section()
    if not rows:
        table.add_row("(no wire with mass: give the materials' density)", "", "", "", "", "", "")
    return table
