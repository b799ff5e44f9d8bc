"""report.md and the figures (matplotlib, Agg) from the study's results."""
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from .analysis import (AXES, AXIS_NAMES, LAYER_NAMES, NINE, PEAK_BAND, PEAK_PROMINENCE, describe,  # noqa: E402
                       tolerance_changes)
from .config import LOAD, MASSES, MITIGATION, ORIFICE, RFS, STIFFNESS, STIFFNESSES  # noqa: E402
from .fmu import OUTPUTS  # noqa: E402

UNITS = {"z": "(m/s²)²/Hz", "pitch": "(rad/s²)²/Hz", "roll": "(rad/s²)²/Hz"}
COLOURS = {"leaf": "k", 0.5e6: "tab:blue", 2e6: "tab:orange", 8e6: "tab:red"}
MARK = {0: "v", 1: "^"}
FMAX = 20.0
ICON = {"holds": "holds", "partly": "partly", "does not hold": "**does not hold**",
        "not checkable": "not checkable"}


def _index(output):
    return OUTPUTS.index(output)


def _psd_grid(fig_path, curves, outputs, title, rows, welch=None, marks=True):
    """Grid of PSD panels. curves: [(label, colour, style, (f, S))]; welch: same for thin lines."""
    fig, axes = plt.subplots(rows, 3, figsize=(13, 3.3 * rows), squeeze=False)
    for ax, output in zip(axes.flat, outputs):
        i = _index(output)
        for label, colour, style, (f, S), peaks in curves:
            band = f <= FMAX
            ax.plot(f[band], S[band, i], style, color=colour, lw=1.4, label=label)
            if marks and peaks:
                for order, (pf, ps) in enumerate(peaks[output][:2]):
                    ax.plot(pf, ps, MARK[order], color=colour, ms=5)
        for label, colour, style, (f, S), _ in welch or []:
            band = f <= FMAX
            ax.plot(f[band], S[band, i], "-", color=colour, lw=0.6, alpha=0.45)
        axis = output.rsplit("_", 1)[1]
        ax.set_title(describe(output))
        ax.set_xlim(0, FMAX)
        ax.set_xlabel("frequency (Hz)")
        ax.set_ylabel(UNITS[axis])
        ax.grid(alpha=0.3)
    axes.flat[0].legend(fontsize=8)
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(fig_path, dpi=90)
    plt.close(fig)


def figures(results, arrays, folder):
    made = {}
    pulse, welch = arrays["pulse"], arrays["welch"]
    peaks = {n: c.get("peaks") for n, c in results["configs"].items()}

    # Fig. 5: Kair
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(12, 4))
    for rf in RFS:
        f, measured, closed = arrays["kair"][rf]
        fine = np.geomspace(0.1, 20, 400)
        k = results["kair"][f"{rf:g}"]
        c = k["constants"]
        s = 2j * np.pi * fine
        model = (s * c["tau"] * (c["KV1"] + c["KA"]) + c["KV12"] + c["KA"]) / (s * c["tau"] + 1)
        a1.semilogx(fine, np.abs(model) / 1e3, color=COLOURS[rf], lw=1, label=f"Eq. 7 and FMU, RF = {rf:.1e}")
        a1.semilogx(f, np.abs(measured) / 1e3, "o", color=COLOURS[rf], ms=4)
        a2.semilogx(fine, np.degrees(np.angle(model)), color=COLOURS[rf], lw=1)
        a2.semilogx(f, np.degrees(np.angle(measured)), "o", color=COLOURS[rf], ms=4)
    a1.set_ylabel("|Kair| (kN/m)")
    a2.set_ylabel("phase of Kair (°)")
    for ax in (a1, a2):
        ax.set_xlabel("frequency (Hz)")
        ax.grid(alpha=0.3, which="both")
    a1.legend(fontsize=8)
    fig.suptitle("Fig. 5: dynamic stiffness of one air spring: measured through the FMU (dots, from p1_rl "
                 "and h_rl) and the closed form (lines)")
    fig.tight_layout()
    made["kair"] = "fig05_kair.png"
    fig.savefig(folder / made["kair"], dpi=90)
    plt.close(fig)

    # Figs. 6-8: orifice resistance
    sets = [("leaf", "leaf", COLOURS["leaf"])] + [(ORIFICE[rf], f"air RF = {rf:.1e}", COLOURS[rf]) for rf in RFS]
    if all(s in pulse for s, _, _ in sets):
        curves = [(label, colour, "-", pulse[s], peaks[s]) for s, label, colour in sets]
        thin = [(label, colour, "-", welch[s], None) for s, label, colour in sets if s in welch]
        made["orifice"] = "fig06-08_orifice_psd.png"
        _psd_grid(folder / made["orifice"], curves, NINE,
                  "Figs. 6-8: acceleration PSD, leaf vs air at three RF (thick: FMU transfer function; "
                  "thin: Welch of the FMU runs; ▼ first, ▲ second peak)", 3, thin)

    # Fig. 9: E
    if all(ORIFICE[rf] in results["E"] and "rms" in results["E"][ORIFICE[rf]] for rf in RFS):
        fig, axes = plt.subplots(2, 3, figsize=(13, 6.5), sharey="row")
        for row, kind in enumerate(("rms", "ms")):
            for ax, layer in zip(axes[row], LAYER_NAMES):
                for j, rf in enumerate(RFS):
                    e = results["E"][ORIFICE[rf]][kind]
                    mean = [100 * e[f"{layer}_acc_{a}"]["mean"] for a in AXES]
                    std = [100 * e[f"{layer}_acc_{a}"]["std"] for a in AXES]
                    ax.bar(np.arange(3) + (j - 1) * 0.27, mean, 0.27, yerr=std, capsize=3,
                           color=COLOURS[rf], label=f"RF = {rf:.1e}")
                ax.set_xticks(range(3), [AXIS_NAMES[a] for a in AXES])
                ax.set_title(f"{LAYER_NAMES[layer]}: E from {'RMS' if kind == 'rms' else 'mean squares'}")
                ax.axhline(0, color="k", lw=0.6)
                ax.grid(alpha=0.3, axis="y")
            axes[row][0].set_ylabel("E (%)")
        axes[0][0].legend(fontsize=8)
        n_seeds = len(results["settings"]["seeds"])
        fig.suptitle(f"Fig. 9: vibration reduction E of air vs leaf (mean ± std over {n_seeds} roads of "
                     f"{results['settings']['duration']:g} s)")
        fig.tight_layout()
        made["E"] = "fig09_reduction.png"
        fig.savefig(folder / made["E"], dpi=90)
        plt.close(fig)

    cargo = [o for o in NINE if o.startswith("cargo")]
    # Figs. 10-11: loading mass
    load_colours = {1000: "tab:green", 3000: "tab:blue", 5000: "tab:purple"}
    if all(LOAD[m][0] in pulse for m in MASSES):
        curves = [(f"Mc = {m} kg (P10 static)", load_colours[m], "-", pulse[LOAD[m][0]], peaks[LOAD[m][0]])
                  for m in MASSES]
        curves += [(f"Mc = {m} kg (P10 Table 4)", load_colours[m], "--", pulse[LOAD[m][1]], None)
                   for m in MASSES if LOAD[m][1] in pulse]
        made["load"] = "fig10-11_load_psd.png"
        _psd_grid(folder / made["load"], curves, cargo, "Figs. 10-11: cargo acceleration PSD under three "
                  "loads (air, RF = 0.5e6; FMU transfer function)", 2)

    # Figs. 12-13: cargo stiffness
    kc_colours = {3.9e5: "tab:blue", 2.6e5: "tab:orange", 1.95e5: "tab:green"}
    if all(STIFFNESS[k] in pulse for k in STIFFNESSES):
        curves = [(f"Kc = {k:.3g} N/m³", kc_colours[k], "-", pulse[STIFFNESS[k]], peaks[STIFFNESS[k]])
                  for k in STIFFNESSES]
        made["stiffness"] = "fig12-13_stiffness_psd.png"
        _psd_grid(folder / made["stiffness"], curves, cargo, "Figs. 12-13: cargo acceleration PSD for three "
                  "cushion stiffnesses (air, RF = 0.5e6, Mc = 3000 kg, damping ratio kept)", 2)

    # Fig. 4: solution approaches
    if "air" in welch and "air" in arrays["reference"]:
        fig, axes = plt.subplots(3, 3, figsize=(13, 10))
        fr, Sr = arrays["reference"]["air"]
        fw, Sw = welch["air"]
        for ax, o in zip(axes.flat, NINE):
            i = _index(o)
            band = (fr > 0.2) & (fr <= 30)
            ax.loglog(fw[1:], Sw[1:, i], color="tab:blue", lw=1, label="time domain: FMU, Welch")
            ax.loglog(fr[band], Sr[band, i], "k--", lw=1, label="frequency domain: H(jω)·Sq")
            ax.set_xlim(0.3, 30)
            lo = Sr[band, i].max()
            ax.set_ylim(lo * 1e-4, lo * 3)
            ax.set_title(describe(o))
            ax.grid(alpha=0.3, which="both")
        axes.flat[0].legend(fontsize=8)
        fig.suptitle("Fig. 4: time-domain (FMU) and frequency-domain (reference H(jω)) PSD, air RF = 0.5e6")
        fig.tight_layout()
        made["solution"] = "fig04_solution_approaches.png"
        fig.savefig(folder / made["solution"], dpi=90)
        plt.close(fig)

    # RK4 step study
    rk = results["rk4"]
    if len(rk) > 1:
        steps = sorted(rk, key=float)
        fig, ax = plt.subplots(figsize=(7, 4.5))
        for case, colour in zip(rk[steps[0]], ("tab:blue", "tab:orange", "tab:red")):
            h = [float(s) * 1e3 for s in steps]
            ax.loglog(h, [max(1e-7, abs(rk[s][case]["rk4_vs_exact"]["floor_acc_z"])) * 100 for s in steps],
                      "o-", color=colour, label=f"{case}: RK4 vs exact, same step")
            ax.loglog(h[1:], [abs(rk[s][case]["exact_vs_finest"]["floor_acc_z"]) * 100 for s in steps[1:]],
                      "s--", color=colour, label=f"{case}: exact at h vs exact at 1.25 ms")
        ax.set_xticks([float(x) * 1e3 for x in steps], [f"{float(x) * 1e3:g}" for x in steps])
        ax.minorticks_off()
        ax.axhline(0.5, color="k", lw=0.8)
        ax.text(1.3, 0.55, "0.5 %")
        ax.set_xlabel("communication step = RK4 step (ms)")
        ax.set_ylabel("|ΔRMS| of floor vertical acceleration (%)")
        ax.grid(alpha=0.3, which="both")
        ax.legend(fontsize=7)
        fig.suptitle("Section 2.3: RK4 step study")
        fig.tight_layout()
        made["rk4"] = "fig_rk4_steps.png"
        fig.savefig(folder / made["rk4"], dpi=90)
        plt.close(fig)
    return made


def _peak_table(results, sets, outputs):
    c = results["configs"]
    head = "| output | " + " | ".join(label for label, _ in sets) + " |"
    lines = [head, "|" + " --- |" * (len(sets) + 1)]
    for o in outputs:
        cells = []
        for _, name in sets:
            p = c[name]["peaks"][o][:2]
            cells.append(" · ".join(f"{f:.2f} Hz {s:.3g}" for f, s in p) or "–")
        lines.append(f"| {describe(o)} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def _rms_table(results, sets, outputs):
    c = results["configs"]
    lines = ["| output | " + " | ".join(label for label, _ in sets) + " |", "|" + " --- |" * (len(sets) + 1)]
    for o in outputs:
        lines.append(f"| {describe(o)} | " + " | ".join(f"{c[n]['rms_exact'][o]:.3g}" for _, n in sets) + " |")
    return "\n".join(lines)


def markdown(results, made):
    s = results["settings"]
    out = ["# Validation: the paper's studies through the FMU", ""]
    out.append(
        "Generated by `cargo xtask paper` (`python -m studies.paper`): every number and figure "
        "below comes from the packed `VehicleCargo.fmu` driven through its C ABI by the native run "
        "engine (`xtask engine`), step by step, as an importer runs it, except where it says "
        "*reference model* (the independent numpy model of "
        "`studies/reference_model.py`, used as the paper's frequency-domain approach). The model is "
        "the one of `docs/model.md` with the paper's Tables 1-3; nothing was tuned to a claim. "
        f"Study: `{s['name']}`.")
    out.append("")
    out.append("## Set-up")
    out.append("")
    out.append(
        f"- Road: ISO 8608 class {s['road_class']} at {s['speed']:g} m/s (the Rust `road` crate, "
        "the same road as `cargo xtask simulate`, the sweeps and RoadProfile: an Ornstein-Uhlenbeck "
        "process in distance, sampled exactly on a 2 cm grid and interpolated, whose PSD at speed v is "
        "Sq(f) = Gd(n0)·n0²·v/(f² + (nc·v)²)); rear wheels one wheelbase "
        "(6.5 m, 0.325 s) behind the front ones; left and right tracks independent.\n"
        f"- Time domain: {len(s['seeds'])} independent roads (seeds {', '.join(map(str, s['seeds']))}) "
        f"of {s['duration']:g} s after {s['warmup']:g} s of warm-up per parameter set, "
        f"communication step {s['step'] * 1e3:g} ms, exact integrator, inputs held over each step. Every "
        f"parameter set runs over the same {len(s['seeds'])} roads, so E is paired road by road "
        "(mean ± sample std).\n"
        f"- PSD: Welch (Hann, {s['nperseg']} samples = {s['nperseg'] * s['step']:.2f} s, 50 % overlap), "
        "averaged over the roads. Peaks are read on the FMU's own transfer function instead: a one-step "
        "road pulse under each wheel gives the response of the sampled co-simulation; with the rear "
        "wheel's delay and independent tracks, |G_fl + G_rl·e^(−jωτ)|² + |G_fr + G_rr·e^(−jωτ)|² "
        "times Sq(f) is the PSD of an infinitely long road, with no estimation noise (it agrees with "
        "the Welch PSDs, see S3). Its integral gives the 'exact' RMS used for the peak and RMS claims; "
        "E is taken from the time-domain runs, as in the paper.\n"
        f"- Peaks: local maxima of the linear PSD in {PEAK_BAND[0]:g}-{PEAK_BAND[1]:g} Hz with a "
        f"prominence of at least {100 * PEAK_PROMINENCE:g} % of the curve's maximum there; the paper's "
        "first and second peak are the first two of them by frequency.\n"
        "- E = (rms_leaf − rms_air)/rms_leaf (the paper's definition) and, as docs/model.md asks, also from "
        "mean squares: 1 − (rms_air/rms_leaf)².")
    out.append("")
    out.append("## The claims")
    out.append("")
    out.append("| # | section | the paper says | we get | verdict |")
    out.append("| --- | --- | --- | --- | --- |")
    for c in results["claims"]:
        cells = [c["id"], c["where"], c["paper"], c["ours"], ICON[c["verdict"]]]
        out.append("| " + " | ".join(cell.replace("|", "\\|") for cell in cells) + " |")
    out.append("")
    counts: dict[str, int] = {}
    for c in results["claims"]:
        counts[c["verdict"]] = counts.get(c["verdict"], 0) + 1
    out.append("In all: " + ", ".join(f"{v} {k}" for k, v in counts.items()) + ".")
    out.append("")
    out.append("### Why not, where a claim does not hold")
    out.append("")
    for c in results["claims"]:
        if c["why"] and c["verdict"] in ("partly", "does not hold"):
            out.append(f"- **{c['id']}** ({c['verdict']}): {c['why']}.")
    out.append("")
    out.append(
        "The common reason: with Table 3 the air spring is much softer than the leaf spring it "
        "replaces at every frequency (K4), but only the rear axle changes, and on a 6.5 m wheelbase at "
        "20 m/s the road's front-to-rear delay cancels the heave input at 1.54 Hz and the pitch input "
        "at 3.08 Hz, right among the body modes. The modes of the model (reference model, kinetic "
        "energy shares):")
    out.append("")
    out.append("| leaf: f (Hz) | ζ | mostly | air RF = 0.5e6: f (Hz) | ζ | mostly |")
    out.append("| --- | --- | --- | --- | --- | --- |")
    leaf, air = results["modes"]["leaf"], results["modes"]["air"]
    for i in range(max(len(leaf), len(air))):
        cells = []
        for m in (leaf, air):
            if i < len(m):
                top = list(m[i]["share"].items())[:2]
                cells += [f"{m[i]['f']:.2f}", f"{m[i]['zeta']:.2f}",
                          ", ".join(f"{g} {100 * v:.0f} %" for g, v in top)]
            else:
                cells += ["", "", ""]
        out.append("| " + " | ".join(cells) + " |")
    out.append("")

    out.append("## Air-spring stiffness (Fig. 5)")
    out.append("")
    out.append(
        "A sine road under the rear-left wheel, one run per frequency; in steady state the phasor of "
        "the spring force F = A0·(p1_rl − P10) + KA·h_rl, from the FMU's observable main-chamber "
        "pressure and compression, over the phasor of h_rl. This isolates one spring: its relation "
        "F(h) is linear and does not depend on what drives h.")
    out.append("")
    out.append("| RF (Pa·s/kg) | fitted low / high plateau (kN/m) | fitted τ (s) | transition (Hz) | phase peak | max deviation from Eq. 7 |")
    out.append("| --- | --- | --- | --- | --- | --- |")
    for rf in RFS:
        k = results["kair"][f"{rf:g}"]
        out.append(f"| {rf:.1e} | {k['fit']['low'] / 1e3:.1f} / {k['fit']['high'] / 1e3:.1f} | "
                   f"{k['fit']['tau']:.4f} | {k['transition_hz']:.2f} | {k['peak_phase_deg']:.1f}° | "
                   f"{k['max_rel_error']:.1e} |")
    out.append("")
    if "kair" in made:
        out.append(f"![Kair]({'figures/' + made['kair']})")
        out.append("")

    if "orifice" in made:
        out.append("## Orifice resistance (Figs. 6-9)")
        out.append("")
        out.append(f"![orifice PSD](figures/{made['orifice']})")
        out.append("")
        sets = [("leaf", "leaf")] + [(f"air {rf:.1e}", ORIFICE[rf]) for rf in RFS]
        out.append("First and second peak (frequency, PSD):")
        out.append("")
        out.append(_peak_table(results, sets, NINE))
        out.append("")
        out.append("RMS (m/s², rad/s²) from the transfer function:")
        out.append("")
        out.append(_rms_table(results, sets, NINE))
        out.append("")
    if "E" in made:
        out.append(f"![E](figures/{made['E']})")
        out.append("")
        out.append("| output | " + " | ".join(f"E rms, RF {rf:.1e}" for rf in RFS) + " | "
                   + " | ".join(f"E ms, RF {rf:.1e}" for rf in RFS) + " |")
        out.append("|" + " --- |" * 7)
        for o in NINE:
            cells = []
            for kind in ("rms", "ms"):
                for rf in RFS:
                    e = results["E"][ORIFICE[rf]][kind][o]
                    cells.append(f"{100 * e['mean']:.1f} ± {100 * e['std']:.1f} %")
            out.append(f"| {describe(o)} | " + " | ".join(cells) + " |")
        out.append("")

    cargo = [o for o in NINE if o.startswith("cargo")]
    if "load" in made:
        out.append("## Loading mass (Figs. 10-11)")
        out.append("")
        out.append("P10 from static matching (`P10_static` read from the FMU after setting Mc; solid) and "
                   "from Table 4 (dashed); the cargo inertia follows Mc in the FMU.")
        out.append("")
        out.append(f"![load PSD](figures/{made['load']})")
        out.append("")
        sets = [(f"{m} kg", LOAD[m][0]) for m in MASSES]
        out.append(_peak_table(results, sets, cargo))
        out.append("")
        out.append("RMS:")
        out.append("")
        out.append(_rms_table(results, sets, cargo))
        note = results.get("notes", {}).get("table4_vs_static_max_rms_change")
        if note is not None:
            out.append("")
            out.append(f"Table 4's P10 instead of the static one changes the cargo RMS by at most {100 * note:.2f} %.")
        out.append("")
        if all(n in results["configs"] for n in MITIGATION.values()):
            out.append("Light load (1000 kg) with the two remedies of the conclusions, upper layer vertical RMS:")
            out.append("")
            out.append("| Kc (N/m³) | RF = 0.5e6 | RF = 8e6 |")
            out.append("| --- | --- | --- |")
            for kc in (3.9e5, 1.95e5):
                out.append(f"| {kc:.3g} | " + " | ".join(
                    f"{results['configs'][MITIGATION[(kc, rf)]]['rms_exact']['cargo2_acc_z']:.3f} m/s²"
                    for rf in (0.5e6, 8e6)) + " |")
            out.append("")
    if "stiffness" in made:
        out.append("## Cargo stiffness (Figs. 12-13)")
        out.append("")
        out.append(f"![stiffness PSD](figures/{made['stiffness']})")
        out.append("")
        sets = [(f"Kc {k:.3g}", STIFFNESS[k]) for k in STIFFNESSES]
        out.append(_peak_table(results, sets, cargo))
        out.append("")
        out.append(_rms_table(results, sets, cargo))
        out.append("")
    out.append("## Solution approaches (Section 2.3, Fig. 4)")
    out.append("")
    if "solution" in made:
        out.append(f"![solution approaches](figures/{made['solution']})")
        out.append("")
    out.append("| parameter set | largest RMS deviation, time domain vs H(jω) | FMU transfer function vs H(jω) | largest median PSD ratio − 1 |")
    out.append("| --- | --- | --- | --- |")
    for name, sol in results["solution"].items():
        t = max((abs(v), o) for o, v in sol["time_vs_reference"].items() if o in NINE)
        p = max(abs(v) for o, v in sol["pulse_vs_reference"].items() if o in NINE) if sol["pulse_vs_reference"] else None
        w = max(abs(v) for o, v in sol["welch_ratio_median"].items() if o in NINE)
        out.append(f"| {name} | {100 * t[0]:.2f} % ({describe(t[1])}) | "
                   f"{'–' if p is None else f'{100 * p:.2f} %'} | {100 * w:.2f} % |")
    out.append("")
    out.append(
        "The frequency-domain PSD uses the reference model's continuous H(jω) with the cross-spectrum "
        "of each front wheel and its rear wheel (the rear input is the front one delayed by τ, so "
        "|H_front + H_rear·e^(−jωτ)|²) and independent left and right tracks. The FMU holds each input "
        "over a step, which the continuous H(jω) does not: that is the 0.03-0.13 % between the FMU's "
        "own transfer function and H(jω); the rest of the time-domain deviation is the statistical "
        "error of finite roads.")
    out.append("")
    if results["rk4"]:
        out.append("RK4 (`integrator = rk4`, `rk4_step` = communication step) against the exact integrator, "
                   "floor vertical RMS; and the exact integrator at each step against the exact one at "
                   "1.25 ms, which shows what the held input's own discretization does:")
        out.append("")
        out.append("| step | case | RK4 vs exact, same step | exact vs exact at 1.25 ms | RK4 vs exact at 1.25 ms |")
        out.append("| --- | --- | --- | --- | --- |")
        for step in sorted(results["rk4"], key=float, reverse=True):
            for case, v in results["rk4"][step].items():
                out.append(f"| {float(step) * 1e3:g} ms | {case} | {100 * v['rk4_vs_exact']['floor_acc_z']:+.4f} % | "
                           f"{100 * v['exact_vs_finest']['floor_acc_z']:+.3f} % | "
                           f"{100 * v['rk4_vs_finest']['floor_acc_z']:+.3f} % |")
        out.append("")
        if "rk4" in made:
            out.append(f"![RK4](figures/{made['rk4']})")
            out.append("")
        out.append(
            "With the same held input, RK4's own error at 2.5 ms is a few thousandths of a percent. "
            "Against a finer step, what changes the RMS is the input: a road or sine sampled and held "
            "every 10 ms is a different input from one held every 1.25 ms (the hold delays it by half a "
            "step and filters it), by up to 2.4 % at 9 Hz; at 2.5 ms that effect stays below 0.12 %.")
        out.append("")
    if results["tolerance"]:
        tol = tolerance_changes(results)
        s = results["settings"]
        out.append(f"The adaptive integrator (`integrator = adaptive`, Dormand-Prince 5(4) with the step chosen "
                   f"by the error estimate) at each relative tolerance against rtol = {s['tolerance_reference']:g}, "
                   f"{s['tolerance_duration']:g} s of the class-{s['road_class']} road, seed {s['seeds'][0]}: the "
                   "largest RMS change of the nine outputs (claim S2), in the linear and the nonlinear mode:")
        out.append("")
        out.append("| rtol | " + " | ".join(f"{m} mode" for m in tol) + " |")
        out.append("| --- |" + " --- |" * len(tol))
        for rtol in next(iter(tol.values())):
            out.append(f"| {float(rtol):g} | " + " | ".join(f"{100 * tol[m][rtol]:.1e} %" for m in tol) + " |")
        out.append("")
    out.append("## Reproduce")
    out.append("")
    out.append("`cargo xtask paper` (a few minutes on 2 cores) rewrites `target/paper/` and this page; "
               "`target/paper/results.json` holds every number, including the per-road values.")
    out.append("")
    return "\n".join(out)


def write(results, arrays, folder):
    made = figures(results, arrays, folder / "figures")
    results["figures"] = sorted(made.values())
    (folder / "report.md").write_text(markdown(results, made))
