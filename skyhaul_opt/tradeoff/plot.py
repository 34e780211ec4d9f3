"""The relays-vs-lambda curve of :mod:`skyhaul_opt.tradeoff.pareto`, with its knee marked."""

from __future__ import annotations

from typing import TYPE_CHECKING

from matplotlib.axes import Axes

if TYPE_CHECKING:  # the curve's module runs solvers; the picture needs only its fields
    from skyhaul_opt.tradeoff.pareto import ParetoCurve


def plot_pareto(curve: ParetoCurve, ax: Axes | None = None) -> Axes:
    """Best verified ``lambda`` per relay budget (a step line), the knee and proven points.

    Parameters
    ----------
    curve
        The curve.
    ax
        Axes to draw on (``None``: a new figure).

    Returns
    -------
    matplotlib.axes.Axes
        The axes drawn on.
    """
    if ax is None:
        import matplotlib.pyplot as plt

        _, ax = plt.subplots(figsize=(6, 4))
    budgets = [p.budget for p in curve.points]
    lams = [p.lam for p in curve.points]
    ax.step(budgets, lams, where="post", color="tab:blue", label=f"{curve.method} (verified)")
    ax.plot(budgets, lams, "o", color="tab:blue", markersize=4)
    proven = [p for p in curve.points if p.proven]
    if proven:
        ax.plot(
            [p.budget for p in proven],
            [p.lam for p in proven],
            "s",
            color="black",
            fillstyle="none",
            label="proven best on the MILP's grid",
        )
    if curve.knee is not None:
        knee = curve.points[curve.knee]
        ax.plot([knee.budget], [knee.lam], "*", color="tab:red", markersize=14, label="knee")
        ax.annotate(
            f"knee: {knee.budget} relays, lambda {knee.lam:.2f}",
            (knee.budget, knee.lam),
            textcoords="offset points",
            xytext=(8, -14),
        )
    ax.set_xlabel("relays allowed")
    ax.set_ylabel("best lambda found")
    ax.set_ylim(0, max(1.05, max(lams, default=1.0) * 1.05))
    ax.set_xticks(budgets if len(budgets) <= 20 else ax.get_xticks())
    ax.grid(alpha=0.3)
    ax.legend(loc="lower right")
    return ax
