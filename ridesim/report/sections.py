"""The sections of the report, from the content of :func:`ridesim.report.build.collect`."""

from __future__ import annotations

from .html import esc, figure, num_cell, number, page, table, text_cell, verdict_class
from .sources import location

#: The paper the model implements, as a reader can look it up (docs/references.md#paper; its
#: authors and journal are not in the text the project has: docs/references.md#unconfirmed, U1).
PAPER = ('"Mathematical Modeling and Simulation of Suspended Equipment Impact on Car Body Modes" '
         "(MDPI, 2022, CC BY 4.0)")

#: Units of the vehicle parameters by key (the units of the vehicle file, docs/lateral-model.md);
#: keys not listed are dimensionless or text.
_UNITS = {"length": "m", "mass": "kg", "pitch_inertia": "kg m^2", "EI": "N m^2",
          "bending_frequency_bare": "Hz", "bending_frequency_rigid_equipment": "Hz",
          "mu_I": "N m^2 s", "centre_distance": "m", "wheelbase": "m", "stiffness": "N/m",
          "damping": "N s/m", "start": "m", "end": "m", "wheelset_mass": "kg", "position": "m",
          "mount_offsets": "m", "mount_stiffness": "N/m", "mount_damping": "N s/m",
          "frequency": "Hz", "anti_roll_stiffness": "N m/rad", "f11": "N", "f22": "N",
          "rolling_radius": "m", "semi_contact_distance": "m", "height": "m", "width": "m",
          "cog_height": "m", "floor_height": "m", "semi_spacing": "m"}
_SUFFIX_UNITS = (("_inertia", "kg m^2"), ("_height", "m"), ("_width", "m"), ("_spacing", "m"),
                 ("_stiffness", "N/m"), ("_damping", "N s/m"), ("_mass", "kg"))


def unit_of(key: str) -> str:
    """Unit of a vehicle parameter by its key ("-" for dimensionless values and text)."""
    if key in _UNITS:
        return _UNITS[key]
    for suffix, unit in _SUFFIX_UNITS:
        if key.endswith(suffix):
            return unit
    return "-"


def _flatten(d: dict, prefix: str = "") -> list:
    out = []
    for k, v in d.items():
        if isinstance(v, dict):
            out += _flatten(v, f"{prefix}{k}.")
        else:
            out.append((f"{prefix}{k}", k, v))
    return out


def _value(v) -> str:
    if v is None:
        return "not set"
    if isinstance(v, float):
        return f"{v:.6g}"
    return str(v)


def header(c: dict) -> str:
    f = c["file"]
    return (f"<h1>Ride-comfort trial report: {esc(c['path'])}</h1>\n"
            f"<p>{c['n_runs']} runs, directions {esc(', '.join(c['directions']))}; result file "
            f"format {esc(f.get('format', ''))} version {esc(f.get('format_version', ''))}, store "
            f"level {esc(f.get('store', 'outputs'))}, written by ridesim "
            f"{esc(f.get('software_version', ''))} on {esc(f.get('created_utc', ''))}. Criteria: "
            f"{esc(', '.join(x.upper() for x in c['criteria']))}.</p>\n"
            "<p class=\"note\">Every ride index below is the value stored in the file, as "
            f"<code>ridesim info {esc(c['path'])} --json</code> prints it (2 decimals shown; every "
            "digit in each cell's data-value attribute). Wz is the mean over the 5 s blocks; Wz FD "
            "is the exact frequency-domain value for the same spectrum and band.</p>")


def software(c: dict) -> str:
    rows = [[text_cell(x["software_version"]), num_cell(x["runs"], "runs", 0),
             f"<td><code>{esc(x['command_line'])}</code></td>"] for x in c["commands"]]
    return "<h2>Software and command lines</h2>\n" + table(
        ["ridesim version", "runs", "command line"], rows)


def vehicles(c: dict) -> str:
    parts = ["<h2>Vehicle and load cases</h2>",
             "<p class=\"note\">The parameters each run used, as stored in the file "
             "(vehicle_json). The source column is the comment of the vehicle file (and of its "
             "base) on or just above the key, read from the file as it is now "
             "(<code>ridesim/parameters/NAME.toml</code> for a preset); docs/lateral-model.md "
             "discusses the lateral values. \"not set\": the key is absent from the vehicle file and the "
             "model uses its default or derives the value (e.g. EI from the calibration "
             "frequency, a mount's stiffness from its frequency ratio).</p>"]
    for lc in c["load_cases"]:
        p = lc["parameters"]
        parts.append(f"<h3>{esc(lc['vehicle'])}, {esc(lc['load'])} (directions "
                     f"{esc(', '.join(lc['directions']))})</h3>")
        parts.append(f"<p>{esc(p.get('name', ''))}: {esc(p.get('description', ''))}. Origin: "
                     f"{esc(p.get('origin', ''))}.{(' Note: ' + esc(p['note'])) if p.get('note') else ''}</p>")
        if lc["system"] and lc["system"].get("EI_Nm2"):
            parts.append(f"<p>Car-body bending stiffness EI = {lc['system']['EI_Nm2']:.6g} N m^2 "
                         f"(calibration: {esc(lc['system'].get('calibration'))}).</p>")
        src = lc.get("sources") or {}
        if lc.get("sources_note"):
            parts.append(f"<p class=\"note\">Sources: {esc(lc['sources_note'])}.</p>")
        flat = [(k, leaf, v) for k, leaf, v in _flatten({k: v for k, v in p.items() if k not in
                ("name", "description", "note", "origin", "equipment")})]
        parts.append(table(["parameter", "value", "unit", "source (vehicle file)"],
                           [[text_cell(k), text_cell(_value(v)), text_cell(unit_of(leaf)),
                             text_cell(src.get(location(k), ""), "source")]
                            for k, leaf, v in flat], css="params"))
        eq = p.get("equipment") or []
        if eq:
            keys = ["name", "mass", "position", "mounting", "frequency", "frequency_ratio",
                    "damping_ratio"]
            rows = []
            for i, e in enumerate(eq):
                notes = [f"{k}: {src[(('equipment', i), k)]}" for k in keys[1:] + ["mount_offsets",
                         "pitch_inertia"] if (("equipment", i), k) in src]
                rows.append([text_cell(_value(e.get(k))) for k in keys] + [text_cell("; ".join(notes))])
            parts.append(table([f"{k} [{unit_of(k)}]" if unit_of(k) != "-" else k for k in keys]
                               + ["sources (vehicle file)"], rows, css="params"))
    return "\n".join(parts)


def tracks(c: dict) -> str:
    rows = [[text_cell(t["kind"]), text_cell(t["name"]), text_cell(t["source"]),
             text_cell(" - ".join(f"{b:g}" for b in t["band_m"])), text_cell(t["method"]),
             text_cell(", ".join(str(s) for s in t["seeds"])), text_cell(", ".join(t["directions"])),
             text_cell(", ".join(f"{v:g}" for v in t["speeds"]))] for t in c["tracks"]]
    return "<h2>Track</h2>\n" + table(["kind", "spectrum or profile", "source", "band [m]",
                                       "realisation", "seeds", "directions", "speeds [km/h]"], rows)


def ride_tables(c: dict) -> str:
    sperling = [x for x in c["criteria"] if x != "en12299"]
    parts = ["<h2>Ride index</h2>"]
    for d in c["directions"]:
        parts.append(f"<h3>{esc(d.capitalize())} Sperling ride index</h3>")
        rows = []
        for r in c["tables"][d]:
            cells = [text_cell(r["load"], "load"), num_cell(r["speed_kmh"], "speed_kmh", 0),
                     num_cell(r["seed"], "seed", 0), text_cell(r["position"], "position"),
                     num_cell(r["x_m"], "x_m", 2), text_cell(r["method"], "method"),
                     num_cell(r["ride_index"], "ride_index"), num_cell(r["max"], "max"),
                     num_cell(r["p95"], "p95"), num_cell(r["ride_index_fd"], "ride_index_fd")]
            cells += [text_cell(r["verdicts"][s], f"verdict_{s}", verdict_class(s, r["verdicts"][s]))
                      for s in sperling]
            rows.append(({"data-run": r["run"], "data-position": r["position"],
                          "data-method": r["method"]}, cells))
        parts.append(table(["load", "speed [km/h]", "seed", "position", "x [m]", "method", "Wz",
                            "Wz max", "Wz p95", "Wz FD"] + [f"verdict ({s.upper()})" for s in sperling],
                           rows, css="ride", attrs={"data-source": "info", "data-direction": d}))
        parts.append(figure(c["figures"][d], f"{d.capitalize()} ride index against speed (mean over "
                            "the seeds; dashed: frequency domain), over the verdict bands"
                            + ("; markers: measured values, one shape per position, filled tare, "
                               "open loaded" if c["trials"] else ""), f"fig-ride-{d}"))
    return "\n".join(parts)


def en12299(c: dict) -> str:
    if "en12299" not in c["criteria"]:
        return ""
    parts = ["<h2>EN 12299 continuous comfort</h2>",
             "<p class=\"note\">C_C: rms of the weighted floor acceleration over each 5 s block "
             "(Wb vertical, Wd lateral; <code>ridesim.comfort.en12299_continuous</code>), computed "
             "by the report from the stored time histories; the verdict rates the largest block on "
             "the EN 12299 C_C scale (recalled from the standard, unconfirmed: "
             "docs/references.md, U11). EN 12299's mean comfort N_MV needs the three axes over 5 "
             "minutes and is not given.</p>"]
    for d in c["directions"]:
        rows = [({"data-run": r["run"], "data-position": r["position"]},
                 [text_cell(r["load"]), num_cell(r["speed_kmh"], "speed_kmh", 0),
                  num_cell(r["seed"], "seed", 0), text_cell(r["position"]),
                  num_cell(r["blocks"], "blocks", 0), num_cell(r["cc_mean"], "cc_mean", 3),
                  num_cell(r["cc_max"], "cc_max", 3),
                  text_cell(r["verdict"], "verdict_en12299", verdict_class("en12299-cc", r["verdict"]))])
                for r in sorted(c["en12299"].get(d, []),
                                key=lambda r: (r["load"] != "tare", r["load"], r["speed_kmh"], r["seed"],
                                               c["positions"].index(r["position"])))]
        parts.append(f"<h3>{esc(d.capitalize())}</h3>")
        parts.append(table(["load", "speed [km/h]", "seed", "position", "blocks", "C_C mean [m/s^2]",
                            "C_C max [m/s^2]", "verdict (EN 12299, C_C max)"], rows, css="en12299",
                           attrs={"data-direction": d}))
    return "\n".join(parts)


def comparison(c: dict) -> str:
    if not c["trials_path"]:
        return ""
    parts = [f"<h2>Measured against simulated</h2>\n<p>Measured values: {esc(c['trials_path'])} "
             f"({len(c['trials'])} values). Simulated: mean over the seeds. Difference in index "
             "points and in percent of the measured value (the convention of " + esc(PAPER) + ", Sec. 4).</p>"]
    rows = [[num_cell(x["speed_kmh"], "speed_kmh", 0), text_cell(x["load"], "load"),
             text_cell(x["direction"], "direction"), text_cell(x["position"], "position"),
             text_cell(x["method"], "method"), num_cell(x["simulated"], "simulated"),
             num_cell(x["measured"], "measured"), num_cell(x["difference"], "difference"),
             num_cell(x["percent"], "percent", 1), text_cell(x["verdict_simulated"]),
             text_cell(x["verdict_measured"]), text_cell(x["source"])] for x in c["comparison"]]
    scale = c.get("comparison_scale", "rdso").upper()
    parts.append(table(["speed [km/h]", "load", "direction", "position", "method", "Wz sim",
                        "Wz meas", "diff", "diff [%]", f"verdict sim ({scale})",
                        f"verdict meas ({scale})", "source"], rows, css="comparison"))
    if not rows:
        parts.append("<p>No measured value matches a run (speed, load, direction, position).</p>")
    notes = c.get("trial_notes", [])
    if notes:   # the rows left out of the table, each said (what `ridesim compare` prints)
        n = len(notes)
        parts.append(f'<p class="trial-notes">{n} measured value{"s" if n > 1 else ""} of '
                     f'{len(c["trials"])} match{"" if n > 1 else "es"} no run of this file and '
                     f'{"are" if n > 1 else "is"} not in the table:</p>\n<ul class="trial-notes">'
                     + "".join(f"<li>{esc(x)}</li>" for x in notes) + "</ul>")
    return "\n".join(parts)


def psds(c: dict) -> str:
    parts = ["<h2>Acceleration PSDs at the evaluation points</h2>"]
    if not c["histories"]:
        return parts[0] + ("\n<p>The file was written with <code>--store summary</code>: it holds no "
                           "time histories, so no PSD is shown.</p>")
    for (d, load), uri in c["psd"].items():
        parts.append(figure(uri, f"Car-body acceleration PSD, {d}, {load}: Welch estimate, 5 s Hann "
                            "segments (or the whole record), one-sided, (m/s^2)^2/Hz; several seeds at "
                            "a speed: their mean", f"fig-psd-{d}-{load}"))
    return "\n".join(parts)


def stability(c: dict) -> str:
    if not c["stability"]:
        return ""
    parts = ["<h2>Lateral stability</h2>",
             "<p class=\"note\">Linear critical speed (the least-damped mode's damping crosses "
             "zero; scan 20-500 km/h in 20 km/h steps refined by root-finding, as <code>ridesim "
             "stability</code>) at each equivalent conicity, and the least-damped mode at the speeds "
             "of the result file.</p>"]
    for s in c["stability"]:
        limit = s["operating_limit_kmh"]
        rows = []
        for x in s["critical"]:
            v = x["critical_speed_kmh"]
            verdict = ("stable over the scan" if v is None else "WITHIN the trial speeds" if v <= limit
                       else f"{100 * (v / limit - 1):.0f} % above {limit:.0f} km/h")
            rows.append([num_cell(x["conicity"], "conicity", 3), num_cell(v, "critical_speed_kmh", 1),
                         num_cell(x["frequency_hz"], "frequency_hz", 2), text_cell(x["mode"] or "-"),
                         text_cell(verdict + (f"; {x['note']}" if x["note"] else ""))])
        parts.append(f"<h3>{esc(s['vehicle'])}, {esc(s['load'])}</h3>")
        parts.append(table(["conicity [-]", "V_crit [km/h]", "f [Hz]", "mode", "verdict"], rows,
                           css="critical", attrs={"data-load": s["load"]}))
        parts.append(table(["speed [km/h]", "f [Hz]", "damping ratio [-]", "least-damped mode"],
                           [[num_cell(m["speed_kmh"], "speed_kmh", 0),
                             num_cell(m["frequency_hz"], "frequency_hz", 2),
                             num_cell(m["damping_ratio"], "damping_ratio", 4), text_cell(m["mode"])]
                            for m in s["at_file_speeds"]], css="least-damped",
                           attrs={"data-load": s["load"]}))
    parts.append(figure(c["stability_figure"], "Damping ratio of the least-damped lateral mode "
                        "against speed (conicity of the vehicle file)", "fig-stability"))
    return "\n".join(parts)


def safety(c: dict) -> str:
    """Running safety and stability of the nonlinear lateral runs (none: no section)."""
    rows = c.get("safety") or []
    if not rows:
        return ""
    parts = ["<h2>Running safety and stability (nonlinear lateral runs)</h2>",
             "<p class=\"note\">From each run's wheel-rail forces (docs/nonlinear-model.md): the "
             "largest 2 m sliding means of the sum of Y (Prud'homme's limit 10 + 2 Q0/3 kN) and of "
             "Y/Q (EN 14363's 0.8, Nadal's limit at the flange angle and the friction), the largest "
             "wheel unloading, and the largest sliding rms over 100 m of the sum of Y and of the "
             "bogie frame's lateral acceleration, band-passed to f0 &plusmn; 2 Hz, against their "
             f"limits. Contact: {esc(str(rows[0].get('wheel_rail_table', '')))}; friction "
             f"{esc(str(rows[0].get('friction', '')))}.</p>"]
    body = []
    for r in rows:
        ok = r["sum_y_ok"] and r["y_q_ok"] and r["delta_q_ok"]
        verdict = ("within the limits" if ok else "limit exceeded") + \
            ("; stable" if r["stable"] else "; unstable (EN 14363)")
        body.append(({"data-run": r["run"]},
                     [text_cell(r["load"]), num_cell(r["speed_kmh"], "speed_kmh", 0),
                      num_cell(r["seed"], "seed", 0), num_cell(r["sum_y_max_kn"], "sum_y_max_kn", 1),
                      num_cell(r["sum_y_limit_kn"], "sum_y_limit_kn", 1), num_cell(r["y_q_max"], "y_q_max", 2),
                      num_cell(min(r["y_q_limit_nadal"], r["y_q_limit_en14363"]), "y_q_limit", 2),
                      num_cell(r["delta_q_max"], "delta_q_max", 2),
                      num_cell(r["sum_y_rms_max_kn"], "sum_y_rms_max_kn", 2),
                      num_cell(r["frame_acc_rms_max"], "frame_acc_rms_max", 2), text_cell(verdict)]))
    parts.append(table(["load", "speed [km/h]", "seed", "sum Y 2 m max [kN]", "limit [kN]",
                        "Y/Q 2 m max", "limit", "unloading max", "sum Y rms max [kN]",
                        "frame rms max [m/s^2]", "verdict"], body, css="safety"))
    return "\n".join(parts)


def criteria_used(c: dict) -> str:
    from ..comfort import criteria

    scales = criteria()
    rows = []
    for name in c["criteria"]:
        s = scales["en12299-cc" if name == "en12299" else name]
        limits = "; ".join(f"{'<=' if r['inclusive'] else '<'} {r['upper']:g}: {r['verdict']}"
                           for r in s["limits"]) + f"; else: {s['above_all']}"
        rows.append([text_cell(name.upper()), text_cell(s["quantity"]), text_cell(limits),
                     text_cell(s["source"] + (" (unconfirmed)" if s.get("unconfirmed") else ""))])
    return "<h2>Criteria</h2>\n" + table(["scale", "quantity", "limits", "source"], rows)


def render(c: dict) -> str:
    """The report page of the content ``c`` of :func:`ridesim.report.build.collect`."""
    from .sensitivity import section as sensitivity

    body = "\n".join(s for s in (header(c), ride_tables(c), en12299(c), safety(c), comparison(c),
                                 psds(c), stability(c), sensitivity(c.get("sensitivity", [])),
                                 vehicles(c), tracks(c), software(c), criteria_used(c))
                     if s)
    return page(f"ridesim report: {c['path']}", body)


__all__ = ["number", "render", "unit_of"]
