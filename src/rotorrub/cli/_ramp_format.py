"""The text summary of a model's ramp (``rotorrub runup --model``, ``rotorrub run --model`` with a speed rate)."""

from __future__ import annotations


def format_model_ramp(report: dict, si: bool, command: str = "runup") -> str:
    """A model's ramp in a few lines: range and rate, the criticals, per contact the passage, force and motion."""
    if si:
        s = report["si"]
        sp, unit, rate = s["speed_rpm"], "rpm", f"{abs(s['rate_rpm_s']):.4g} rpm/s"
        ends = f"{s['speed_from_rpm']:.6g} -> {s['speed_to_rpm']:.6g} rpm"
        crit = s["criticals_rpm"]
    else:
        sp, unit, rate = report["speed"], "", f"{abs(report['rate']):.4g} (model units)"
        ends = f"{report['speed_from']:.6g} -> {report['speed_to']:.6g} (model units)"
        crit = report["criticals"]
    lines = [f"rotorrub {command}  model {report['model']['name']}  {report['direction']} {ends}  rate {rate}  "
             f"({len(sp)} revolutions)", f"status        {report['status']}",
             "criticals     " + (", ".join(f"{w:.1f}" if si else f"{w:.5g}" for w in crit) + f" {unit} (linear, 1×)" if crit
                                 else "none in the range (linear, 1×)")]
    for k, c in enumerate(report["contacts"]):
        if not c["r_max"]:
            continue
        motion = [f"{c['motion'][0]} from {sp[0]:.6g}"] + [f"{c['motion'][i]} from {sp[i]:.6g}"
                                                          for i in range(1, len(sp)) if c["motion"][i] != c["motion"][i - 1]]
        if si:
            q = report["si"]["contacts"][k]
            p = q["passage"]
            where = (" (in contact with the stator: not a linear critical's passage)" if p["in_contact"] else
                     f" ({p['lag_rpm']:+.1f} rpm from the critical at {p['critical_rpm']:.1f} rpm)"
                     if p["critical_rpm"] is not None else "")
            lines.append(f"contact {c['name']}: largest r {p['peak_um']:.4g} µm at {p['peak_rpm']:.1f} rpm{where}; "
                         f"force max {max(q['force_max_N']):.4g} N; clearance {q['clearance_um']:.4g} µm")
        else:
            p = c["passage"]
            where = (" (in contact with the stator: not a linear critical's passage)" if p["in_contact"] else
                     f" ({p['lag']:+.4g} from the critical at {p['critical']:.4g})" if p["critical"] is not None else "")
            lines.append(f"contact {c['name']}: largest r {p['peak']['r_max']:.4g} at {p['peak']['speed']:.4g}{where}; "
                         f"force max {max(c['force_max']):.4g}; clearance {c['clearance']:.4g}")
        lines.append("  motion      " + "; ".join(motion[:6] + ([f"... {len(motion) - 6} more"] if len(motion) > 6
                                                                 else [])))
    for key, name in (("out", "store"), ("plot", "figure")):
        if report.get(key):
            lines.append(f"{name:<14}{report[key]}")
    return "\n".join(lines)


__all__ = ["format_model_ramp"]
