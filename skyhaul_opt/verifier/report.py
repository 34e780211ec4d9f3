"""What the verifier reports: per link, per radio, per session, and overall."""

from __future__ import annotations

from dataclasses import dataclass, field


@dataclass(frozen=True)
class LinkReport:
    """One undirected link that some route uses.

    ``radio_u`` / ``radio_v`` are radio indices, or ``None`` for a GS with unlimited radios
    (the link then has its own aligned radio). Angles are radians; ``airtime`` is
    ``load / capacity``, the fraction of time the link needs to carry its full load.
    """

    u: str
    v: str
    distance: float
    radio_u: int | None
    radio_v: int | None
    alpha_u: float
    alpha_v: float
    capacity: float
    load: float
    airtime: float
    sessions: tuple[str, ...]


@dataclass(frozen=True)
class RadioReport:
    """One radio that serves at least one link; ``utilization`` is the sum of air-times.

    ``overloaded`` is true when the radio cannot carry the target share of its links' loads
    (``utilization * target > 1`` beyond the tolerance).
    """

    node: str
    radio: int | None
    links: tuple[tuple[str, str], ...]
    utilization: float
    overloaded: bool = False

    @property
    def label(self) -> str:
        """``NODE#m``, or ``NODE#->OTHER`` for a dedicated unlimited GS radio."""
        if self.radio is None:
            other = next(v if u == self.node else u for u, v in self.links)
            return f"{self.node}#->{other}"
        return f"{self.node}#{self.radio}"


@dataclass(frozen=True)
class UplinkReport:
    """One GS's connection to the ground network, when its capacity is finite.

    ``carried`` is the traffic (Mbps) of every path ending (or, downstream, starting) at the
    GS at full demand; ``utilization`` is ``carried / capacity``. A capacity of 0 (an uplink
    that is down, as in the adaptation loop's GS outages; instance files cannot say so) makes
    the utilization infinite when the GS carries anything, and its sessions carry nothing.
    """

    ground_station: str
    carried: float
    capacity: float
    utilization: float
    overloaded: bool = False


@dataclass(frozen=True)
class SessionReport:
    """One session: its paths, its GS(s), and its max-min fair throughput.

    ``satisfaction`` is ``throughput / demand``; ``valid`` is false when a path is broken
    (then the session carries nothing). ``ground_stations`` are the GSs its paths end at
    (start at, downstream), in path order.
    """

    id: str
    demand: float
    paths: tuple[tuple[tuple[str, ...], float], ...]
    valid: bool
    throughput: float
    satisfaction: float
    ground_stations: tuple[str, ...] = ()


@dataclass
class VerificationReport:
    """The verifier's verdict on a configuration.

    Attributes
    ----------
    feasible
        True when there is no reason to reject the configuration.
    lam
        The common satisfaction ``lambda = min(1, min over radios and GS uplinks
        1 / utilization)``.
    target
        The target lambda the configuration was checked against.
    traffic_satisfaction
        Net max-min fair throughput over net demand (the paper's simulation metric);
        ``None`` when fairness was not computed.
    reasons
        Every reason the configuration is infeasible.
    warnings
        Things worth knowing that do not make it infeasible (e.g. an unused relay).
    uplinks
        The GSs with a finite uplink and how much of it the routes need.
    multi_gs
        The instance lists GS sites: the metrics then name each session's GS(s).
    """

    feasible: bool
    lam: float
    target: float
    relay_count: int
    links: list[LinkReport] = field(default_factory=list)
    radios: list[RadioReport] = field(default_factory=list)
    sessions: list[SessionReport] = field(default_factory=list)
    uplinks: list[UplinkReport] = field(default_factory=list)
    traffic_satisfaction: float | None = None
    reasons: list[str] = field(default_factory=list)
    warnings: list[str] = field(default_factory=list)
    multi_gs: bool = False

    def throughputs(self) -> dict[str, float]:
        """Max-min fair throughput (Mbps) per session id."""
        return {s.id: s.throughput for s in self.sessions}

    def metrics(self) -> dict[str, object]:
        """The summary that solution files record."""
        return {
            "feasible": self.feasible,
            "relays": self.relay_count,
            "lambda": self.lam,
            "target_lambda": self.target,
            "traffic_satisfaction": self.traffic_satisfaction,
            "max_radio_utilization": max((r.utilization for r in self.radios), default=0.0),
            "throughput_mbps": self.throughputs(),
            "reasons": list(self.reasons),
            **(self._multi_gs_metrics() if self.multi_gs else {}),
        }

    def _multi_gs_metrics(self) -> dict[str, object]:
        return {
            "ground_stations": {s.id: list(s.ground_stations) for s in self.sessions},
            "uplink_utilization": {u.ground_station: u.utilization for u in self.uplinks},
        }
