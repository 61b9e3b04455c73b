"""The report of a news-recommendation run: the nCTR table per protocol and Fig. 3 of the paper
(nCTR against the number of components n, one panel per protocol)."""

from __future__ import annotations

from collections.abc import Sequence

__all__ = ["TABLE_NS", "format_table", "plot_nctr"]

TABLE_NS = (0, 1, 2, 5, 10, 20)  # the columns of the table: the n of the paper's Fig. 3 discussion


def _label(row) -> str:
    s = row["method"]
    if row.get("gauge"):
        s += f" [{row['gauge']}]"
    if row.get("solver") and row["solver"] != "exact":
        s += f" ({row['solver']})"
    return s


def format_table(result: dict, ns: Sequence[int] = TABLE_NS) -> str:
    """nCTR per method (rows) and n (columns), one block per protocol, then the references."""
    lines = []
    for protocol in result["config"]["protocols"]:
        rows = [r for r in result["rows"] if r["protocol"] == protocol]
        labels = sorted({_label(r) for r in rows})
        show = [n for n in ns if any(r["n"] == n for r in rows)]
        lines.append(f"nCTR, {protocol} ({result['timings'][protocol]['n_eval_events']} events scored)")
        lines.append(f"{'method':<34}" + "".join(f"{'n=' + str(n):>8}" for n in show))
        for lab in labels:
            vals = {r["n"]: r["nctr"] for r in rows if _label(r) == lab}
            lines.append(f"{lab:<34}" + "".join(f"{vals[n]:8.3f}" if n in vals else f"{'-':>8}" for n in show))
        ref = result["references"][protocol]
        lines.append(
            "references: "
            + ", ".join(f"{k} {v['nctr']:.3f} [{v['ci_low']:.3f}, {v['ci_high']:.3f}]" for k, v in ref.items() if v)
        )
        lines.append("")
    return "\n".join(lines)


def plot_nctr(result: dict, path: str) -> None:
    """Fig. 3 layout: nCTR against n for every method, the references as horizontal lines; one
    panel per protocol."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.ticker import MaxNLocator

    protocols = result["config"]["protocols"]
    fig, axes = plt.subplots(1, len(protocols), figsize=(6.4 * len(protocols), 4.8), squeeze=False)
    styles = {
        "lga": ("C0", "o"),
        "lga-no-cost": ("C1", "s"),
        "blr-svd": ("C2", "^"),
        "pca-qr": ("C3", "v"),
        "pca-blr": ("C4", "D"),
    }
    refstyle = {"random": ("0.5", ":"), "popularity": ("k", "--"), "oracle": ("C5", "-.")}
    for ax, protocol in zip(axes[0], protocols):
        rows = [r for r in result["rows"] if r["protocol"] == protocol]
        for lab in sorted({_label(r) for r in rows}):
            rr = sorted((r for r in rows if _label(r) == lab), key=lambda r: r["n"])
            color, marker = styles.get(rr[0]["method"], ("C6", "x"))
            ls = "--" if rr[0].get("gauge") == "minimum-norm" else "-"
            n = [r["n"] for r in rr]
            ax.plot(n, [r["nctr"] for r in rr], ls, color=color, marker=marker, ms=3, label=lab)
            ax.fill_between(n, [r["ci_low"] for r in rr], [r["ci_high"] for r in rr], color=color, alpha=0.08)
        for k, v in result["references"][protocol].items():
            if v:
                c, ls = refstyle[k]
                ax.axhline(v["nctr"], color=c, ls=ls, lw=1, label=f"{k} ({v['nctr']:.2f})")
        ax.xaxis.set_major_locator(MaxNLocator(integer=True))
        ax.set_xlabel("number of components n")
        ax.set_ylabel("nCTR")
        ax.set_title(f"{protocol}")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7, loc="lower right")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
