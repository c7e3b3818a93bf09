"""What a film on a plate did, read from its history: lifted, rocked, toppled flat or came to rest curled.

The seed's observables (its Figs. 4.3 and 4.5) are a tip's height above the plate against time, the
number of rocking cycles, the mean speed of the forward motion (the tip rising away from the plate,
i → ii) and the final state. Here they come from the tracked points' trajectories (``output.markers``,
else the centerline's tip), with thresholds that are stated in the result:

- a *swing* is a rise or fall of a point's height between turning points by at least ``swing`` (a
  hysteresis, so that chatter and round-off are not counted); the tracked point is the one whose height
  varies most;
- a *rocking cycle* is a fall followed by a rise; the rise that first lifts the point off a flat start
  is the curl-up, not a cycle; the height changes between turning points are reported (``swings_mm``),
  so that a rocking that dies out shows as shrinking swings;
- the *forward speed* of a rise is the length of the point's 3D path from 10 % to 90 % of its height
  change divided by the time it took (a rise time: lying still at either end is not motion);
- at the end the film is *at rest* when no tracked point moved faster than ``rest_speed`` between
  records, nor turned, over the last ``rest_window`` of the run, and *flat* when every one is within
  ``flat`` of the plate; *toppled flat* also needs the last move to have been a fall.

- the *centre of pressure* (each step's ``contact_center``: the pressure-weighted mean of the touching
  surface's reference points) is where on the film the plate pushes; its range after the curl-up is
  reported: a rock from tip to base carries it from one end towards the other, a film curling in place
  keeps it near the centre of mass (it is not part of the classification: a reading beside the phase);
- the *phase* of every other tracked point that moves by a swing after the curl-up is the correlation of its
  height with the tracked point's there: a film that rocks about a contact line lifts one extremity as
  it lowers another (a negative correlation: the seed's "rocking from tip to base"); a film that curls
  and flattens in place lifts and lowers them together (all positive).

Classification: a film still moving at the end whose last turn lies further back than ``SETTLING`` times the
longest swing before it took is ``settling`` (its swings have ended and it drifts towards a rest it has not
reached: the run was too short for its final state, and the result says so); otherwise one with at least
one cycle is ``rocking`` (some point moves
against the tracked one, or only one point moves, so that the two cannot be told apart: the reason says
which) or ``breathing`` (every moving point rises and falls with the tracked one); with no cycle to show
it is ``unresolved`` (the run was too short to tell, and the result says so instead of guessing). A film
at rest ``never lifted`` (no point rose by a swing), ``toppled flat`` (lifted, then flat) or is ``at rest
curled`` (lifted, not flat).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from ..scene.errors import positive, require

CLASSES = ("never lifted", "toppled flat", "at rest curled", "rocking", "breathing", "settling", "unresolved")
# A film whose last turn lies further back than this many times its longest earlier swing's duration is settling,
# not swinging. The heat-exchange triangle on the plate, run to 1.5 s: swings of 21–36 ms until 0.29 s, then its
# apex sank for 1.2 s without turning, still at 1.9 mm/s (above the rest speed) at the end; by 3 s it was at rest
# curled.
SETTLING = 3.0


@dataclass(frozen=True)
class MotionCriteria:
    """Thresholds (mm, mm/s, s) of the classification."""

    swing: float
    flat: float
    rest_speed: float = 1.0
    rest_window: float = 0.1  # of the run's duration

    def __post_init__(self):
        positive(self.swing, "motion.swing")
        positive(self.flat, "motion.flat")
        positive(self.rest_speed, "motion.rest_speed")
        require(0.0 < self.rest_window <= 1.0, "motion.rest_window",
                f"expected a fraction in (0, 1], got {self.rest_window}")

    @classmethod
    def for_film(cls, area: float, thickness: float) -> MotionCriteria:
        """Defaults from the film's size √area and thickness: a swing is 2 % of the size (and at least ten
        thicknesses), flat is within 5 % of the size (1 mm for the seed's 30 mm triangle)."""
        size = area**0.5
        return cls(swing=max(0.02 * size, 10.0 * thickness), flat=0.05 * size)


def turning_points(height: np.ndarray, swing: float) -> list[int]:
    """Indices of the alternating extremes of ``height`` (a zig-zag filter): consecutive ones differ by at
    least ``swing``. The first is where the first such move starts, the last where the last one ends."""
    lowest = highest = 0
    points: list[int] = []
    direction = 0  # +1 rising, −1 falling, 0 before the first move of a swing
    extreme = 0
    for i in range(1, len(height)):
        if direction == 0:
            lowest = i if height[i] < height[lowest] else lowest
            highest = i if height[i] > height[highest] else highest
            if height[highest] - height[lowest] >= swing:
                rising = highest > lowest
                points, direction = [lowest if rising else highest], 1 if rising else -1
                extreme = highest if rising else lowest
        elif direction * (height[i] - height[extreme]) >= 0:
            extreme = i
        elif direction * (height[extreme] - height[i]) >= swing:
            points.append(extreme)
            direction, extreme = -direction, i
    if direction != 0:
        points.append(extreme)
    return points


def phases(heights: np.ndarray, tracked: int, start: int, swing: float) -> list[float | None]:
    """The correlation of each point's height with the tracked point's from index ``start`` on (``None`` for
    a point that moves by less than ``swing`` there, whose phase means nothing, and for a tracked point that
    does not move)."""
    window = heights[start:]
    if len(window) < 3 or np.ptp(window[:, tracked]) < swing:
        return [None] * window.shape[1]
    return [float(np.corrcoef(window[:, j], window[:, tracked])[0, 1]) if np.ptp(window[:, j]) >= swing else None
            for j in range(window.shape[1])]


def lowest_phase(motion: dict) -> float | None:
    """The lowest phase correlation of a tracked point other than the tracked one (< 0: some extremity moves
    against it), or ``None`` when no other point moves by a swing."""
    others = [c for j, c in enumerate(motion.get("phase_correlations", []))
              if j != motion["tracked_point"] and c is not None]
    return min(others) if others else None


def _path_length(positions: np.ndarray) -> float:
    return float(np.sum(np.linalg.norm(np.diff(positions, axis=0), axis=1)))


def contact_range(centers, start: int) -> list[list[float]] | None:
    """The centre of pressure's [[x min, x max], [y min, y max]] (mm, reference plane) from index ``start``
    on, over the records where the film touches (``centers`` (n, 2), NaN off the plate); ``None`` if it
    never does there."""
    window = np.asarray(centers, dtype=float)[start:]
    window = window[~np.isnan(window).any(axis=1)]
    if not len(window):
        return None
    return [[float(window[:, k].min()), float(window[:, k].max())] for k in range(2)]


def classify(times, points, plane: float, thickness: float, criteria: MotionCriteria,
             finished: bool = True, contact_centers=None) -> dict:
    """``times`` (n,) s and ``points`` (n, m, 3) mm: the tracked points' mid-thickness positions.
    ``finished``: the run reached its end time (one that failed or was interrupted is ``rocking``,
    ``breathing``, ``settling`` or ``unresolved``: it has no final state). ``contact_centers`` (n, 2),
    optional: the centre of pressure (NaN off the plate), whose range after the curl-up is reported."""
    t = np.asarray(times, dtype=float)
    require(t.ndim == 1 and len(t) >= 2, "motion.times", f"expected at least two recorded times, got {t.shape}")
    require(bool(np.all(np.diff(t) > 0.0)), "motion.times", "expected strictly increasing times")
    x = np.asarray(points, dtype=float)
    x = x[:, None, :] if x.ndim == 2 else x  # one point
    require(x.ndim == 3 and x.shape[0] == len(t) and x.shape[2] == 3, "motion.points",
            f"expected (times, points, 3) positions for {len(t)} times, got {x.shape}")
    heights = x[:, :, 2] - plane - 0.5 * thickness  # of the mid-surface above a film lying on the plate
    tracked = int(np.argmax(np.ptp(heights, axis=0)))
    h = heights[:, tracked]
    turns = turning_points(h, criteria.swing)
    moves = [(a, b) for a, b in zip(turns, turns[1:])]
    rises = [(a, b) for a, b in moves if h[b] > h[a]]
    cycles = sum(1 for (a, b), (c, d) in zip(moves, moves[1:]) if h[b] < h[a] and h[d] > h[c])
    lifted = bool(rises)
    # The curl-up: a first move that rises from a flat start.
    curl = moves[0] if moves and h[moves[0][1]] > h[moves[0][0]] and abs(h[moves[0][0]]) < criteria.flat else None
    rocking_rises = rises[1:] if curl is not None else rises

    def speed(move) -> float:
        """Path length over duration between 10 % and 90 % of the move's height change (a rise time: the
        time spent lying at either end, a plateau, is not motion)."""
        a, b = move
        span = h[a:b + 1]
        change = h[b] - h[a]
        left = a + int(np.nonzero((span - h[a]) / change <= 0.1)[0].max())
        right = a + int(np.nonzero((span - h[a]) / change >= 0.9)[0].min())
        right = max(right, left + 1)
        return _path_length(x[left:right + 1, tracked]) / (t[right] - t[left])

    window_start = t[-1] - criteria.rest_window * (t[-1] - t[0])
    last = max(int(np.searchsorted(t, window_start, side="right")) - 1, 0)
    last = min(last, len(t) - 2)
    # The fastest any tracked point moved between records in the last window, and no turn in it.
    final_speed = float(np.max(np.linalg.norm(np.diff(x[last:], axis=0), axis=2) / np.diff(t[last:])[:, None]))
    at_rest = final_speed < criteria.rest_speed and not any(t[i] > t[last] for i in turns[1:-1])
    flat = bool(np.all(np.abs(heights[-1]) < criteria.flat))
    fell_last = len(turns) >= 2 and h[turns[-1]] < h[turns[-2]]
    if not finished:
        at_rest = False  # a run that did not finish has no final state to report
    # After the curl-up (or from the first move): do the extremities move together or against each other?
    oscillation_start = turns[1] if curl is not None and len(turns) > 1 else (turns[0] if turns else 0)
    phase = phases(heights, tracked, oscillation_start, criteria.swing)
    lowest = lowest_phase({"phase_correlations": phase, "tracked_point": tracked})
    # The swings have ended when the last turn (the start of the move still going on) is long past.
    quiet = float(t[-1] - t[turns[-2]]) if len(turns) >= 3 else 0.0
    longest = max((float(t[b] - t[a]) for a, b in moves[:-1]), default=0.0)
    settling = not at_rest and len(moves) >= 2 and quiet > SETTLING * longest  # finished or not: no final state
    if settling:
        heading = "sinking" if h[turns[-1]] < h[turns[-2]] else "rising"
        kind, why = "settling", (f"{cycles} fall-and-rise cycle(s); its last turn was {quiet:.3g} s before the end, "
                                 f"more than {SETTLING:g}× its longest earlier swing ({longest:.3g} s), and it still "
                                 f"moves ({final_speed:.3g} mm/s over the last window, {heading}): the swings have "
                                 "ended and the film comes to rest; run longer for its final state"
                                 + ("" if finished else " (the run did not complete: resume it with a later end_time)"))
    elif not at_rest:
        if cycles >= 1:
            moving = f"{cycles} fall-and-rise cycle(s), still moving at the end"
            against = [j for j, c in enumerate(phase) if j != tracked and c is not None and c < 0.0]
            if lowest is None:
                kind, why = "rocking", (f"{moving}; only the tracked point moves by a swing, so rocking about a "
                                        "contact line is not told from curling and flattening in place")
            elif against:
                kind, why = "rocking", (f"{moving}; point(s) {', '.join(map(str, against))} fall as the tracked "
                                        "point rises: the film tips from one extremity to another")
            else:
                kind, why = "breathing", (f"{moving}; every moving point rises and falls with the tracked one "
                                          f"(correlations ≥ {lowest:.2f}): the film curls and flattens in place, "
                                          "it does not rock about a contact line")
        else:
            kind = "unresolved"
            why = (f"the run ended at t = {t[-1]:.4g} s with the film still moving ({final_speed:.3g} mm/s over the "
                   "last window) and no rocking cycle yet: too short to classify" if finished else
                   f"the run did not complete (it stopped at t = {t[-1]:.4g} s): no final state")
    elif not lifted:
        kind, why = "never lifted", f"at rest, and no tracked point rose by {criteria.swing:.3g} mm"
    elif flat and fell_last:
        kind, why = "toppled flat", "it lifted, fell back and came to rest with every tracked point near the plate"
    else:
        kind, why = "at rest curled", "it lifted and came to rest with tracked points off the plate"
    speeds = [speed(r) for r in rocking_rises]
    return {
        "classification": kind,
        "reason": why,
        "cycles": cycles,
        "tracked_point": tracked,
        "lift_max_mm": float(np.max(heights)),
        "curl_up_speed_mm_s": speed(curl) if curl is not None else None,
        "forward_tip_speed_mm_s": float(np.mean(speeds)) if speeds else None,
        "forward_tip_speed_spread": float(np.std(speeds) / np.mean(speeds)) if len(speeds) > 1 else None,
        "final_heights_mm": heights[-1].tolist(),
        "final_speed_mm_s": final_speed,
        "turning_points_s": [float(t[i]) for i in turns],
        # The tracked point's height change between turning points: + a rise, − a fall. Shrinking swings are a
        # rocking that dies out.
        "swings_mm": [float(h[b] - h[a]) for a, b in moves],
        # Each point's height correlated with the tracked point's after the curl-up (None: it moves by less than
        # a swing there): negative for a rock about a contact line, all positive for curling in place.
        "phase_correlations": phase,
        # Where the plate's push acted on the film after the curl-up: a rock from one end to the other carries
        # the centre of pressure across the film, curling in place keeps it near the centre of mass.
        "contact_center_range_mm": (contact_range(contact_centers, oscillation_start)
                                    if contact_centers is not None else None),
        "duration_s": float(t[-1] - t[0]),
        "criteria": {"swing_mm": criteria.swing, "flat_mm": criteria.flat, "rest_speed_mm_s": criteria.rest_speed,
                     "rest_window": criteria.rest_window},
    }


def classify_ring(times, centres, angles, lowest, criteria: MotionCriteria, finished: bool = True) -> dict:
    """A ring on the plate, classified by how its centre moves (``times`` (n,) s, ``centres`` (n, 3) mm,
    ``angles`` (n,) degrees: the joint's angle about +y, ``lowest`` (n,) mm: its lowest point's bottom face above
    the plate). ``rolling`` when the centre travels by at least a swing, on or back and forth; otherwise at rest
    (``never lifted``, its lowest point never rising by a swing, else ``at rest curled``) or, still moving at the
    end of a run too short for it, ``unresolved``. Forward is +x; a reversal is a turn of the centre's x by at
    least a swing (the zig-zag filter of ``turning_points``); the roll speeds are the mean speeds of the forward
    and backward moves between reversals."""
    t = np.asarray(times, dtype=float)
    require(t.ndim == 1 and len(t) >= 2, "motion.times", f"expected at least two recorded times, got {t.shape}")
    x = np.asarray(centres, dtype=float)[:, 0]
    rotation = np.unwrap(np.radians(np.asarray(angles, dtype=float)))
    turns = turning_points(x, criteria.swing)
    moves = list(zip(turns, turns[1:]))

    def mean_speed(forward: bool) -> float | None:
        chosen = [(a, b) for a, b in moves if (x[b] > x[a]) == forward]
        return float(np.mean([abs(x[b] - x[a]) / (t[b] - t[a]) for a, b in chosen])) if chosen else None

    travel = float(np.ptp(x))
    window_start = t[-1] - criteria.rest_window * (t[-1] - t[0])
    last = min(max(int(np.searchsorted(t, window_start, side="right")) - 1, 0), len(t) - 2)
    final_speed = float(np.max(np.abs(np.diff(x[last:])) / np.diff(t[last:])))
    at_rest = finished and final_speed < criteria.rest_speed
    lifted = float(np.max(lowest)) >= criteria.swing
    reversals = max(len(turns) - 2, 0)
    if travel >= criteria.swing:
        kind, why = "rolling", (f"its centre travelled {travel:.3g} mm (at least a swing, {criteria.swing:.3g} mm), "
                                f"with {reversals} reversal(s)")
    elif at_rest:
        kind = "at rest curled" if lifted else "never lifted"
        why = (f"at rest: its centre moved by {travel:.3g} mm, under a swing ({criteria.swing:.3g} mm)"
               + ("; it left the plate on the way" if lifted else ""))
    else:
        kind, why = "unresolved", (f"its centre moved by {travel:.3g} mm, under a swing, and "
                                   + (f"still moves ({final_speed:.3g} mm/s) at the end: too short to classify"
                                      if finished else "the run did not complete: no final state"))
    return {
        "classification": kind,
        "reason": why,
        "cycles": reversals // 2,  # back-and-forth cycles of the centre, not rocking cycles
        "travel_mm": travel,
        "net_travel_mm": float(x[-1] - x[0]),
        "reversals": reversals,
        "reversal_times_s": [float(t[i]) for i in turns[1:-1]],
        "roll_forward_speed_mm_s": mean_speed(True),
        "roll_backward_speed_mm_s": mean_speed(False),
        "rotation_deg": float(np.degrees(rotation[-1] - rotation[0])),
        "lift_max_mm": float(np.max(lowest)),  # its lowest point's bottom face above the plate: a hop
        "forward_tip_speed_mm_s": None,  # a tip's rise: not a ring's
        "turning_points_s": [float(t[i]) for i in turns],
        "swings_mm": [float(x[b] - x[a]) for a, b in moves],  # the centre's moves along x between its turns
        "final_speed_mm_s": final_speed,
        "duration_s": float(t[-1] - t[0]),
        "criteria": {"swing_mm": criteria.swing, "flat_mm": criteria.flat, "rest_speed_mm_s": criteria.rest_speed,
                     "rest_window": criteria.rest_window},
    }


def motion_inputs(scene) -> dict | None:
    """What the classification reads from the scene (``None`` for a run that is not dynamic on a plate):
    written into ``summary.json`` so that a results directory is classified without its scene."""
    if scene.dynamics is None or scene.contact is None:
        return None
    thickness = scene.geometry.thickness.minimum()
    criteria = MotionCriteria.for_film(scene.geometry.area(), thickness)
    points = "ring" if scene.geometry.shape == "ring" else "markers" if scene.output.markers else "tip"
    return {"points": points, "plane_mm": scene.contact.plane, "thickness_mm": thickness,
            "criteria": dataclasses.asdict(criteria)}


def classify_steps(inputs: dict | None, steps: list[dict], finished: bool = True) -> dict | None:
    """The classification of a run's step records with ``motion_inputs`` (``None`` without inputs or with
    fewer than two states)."""
    if inputs is None or len(steps) < 2:
        return None
    key = inputs["points"]
    if key == "ring":  # classified by its centre (post.metrics.ring_state)
        rings = [s["ring"] for s in steps]
        motion = classify_ring([s["time"] for s in steps], [r["centre"] for r in rings],
                               [r["angle_deg"] for r in rings], [r["lowest_z"] - inputs["plane_mm"] for r in rings],
                               MotionCriteria(**inputs["criteria"]), finished)
        motion["points"] = key
        return motion
    centers = [s.get("contact_center") or (np.nan, np.nan) for s in steps]
    motion = classify([s["time"] for s in steps], [s[key] for s in steps], inputs["plane_mm"],
                      inputs["thickness_mm"], MotionCriteria(**inputs["criteria"]), finished,
                      contact_centers=centers)
    motion["points"] = key
    return motion


def describe_motion(scene, steps: list[dict], finished: bool = True) -> dict | None:
    """The classification of a dynamic run on a plate (``None`` for any other run or fewer than two states)."""
    return classify_steps(motion_inputs(scene), steps, finished)


def headline(motion: dict) -> str:
    """The headline numbers of a run's motion: a ring's travel, reversals and roll, another film's cycles and lift."""
    if "travel_mm" in motion:
        speeds = " / ".join("—" if v is None else f"{v:.3g}" for v in (motion["roll_forward_speed_mm_s"],
                                                                         motion["roll_backward_speed_mm_s"]))
        return (f"travel {motion['travel_mm']:.3g} mm (net {motion['net_travel_mm']:+.3g}), {motion['reversals']} "
                f"reversal(s), rolled {motion['rotation_deg']:+.3g}°, forward / backward {speeds} mm/s")
    return f"{motion['cycles']} cycle(s), lift {motion['lift_max_mm']:.3g} mm"
