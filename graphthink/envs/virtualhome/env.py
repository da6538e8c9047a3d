"""VirtualHome's evolving-graph simulator, one script line at a time (virtualhome-eval's ScriptExecutor).

`VirtualHomeEnv(graph)` wraps an initial environment graph. `step("[WALK] <kitchen_counter> (11)")` runs the
line with the simulator's own executor; on failure the state is unchanged and the result carries the
simulator's message and its error category (EAI taxonomy: wrong order, missing step, affordance, unseen object,
additional step). `observe()` reports what the agent is close to, faces and holds, from the graph's edges.
"""

from __future__ import annotations

import copy
import logging
import re
from dataclasses import dataclass, field

from graphthink.envs.virtualhome.resources import name_equivalence

_LINE = re.compile(r"^\[(?P<action>\w+)\]((\s*<[^<>]+>\s*\(\d+\))*)\s*$")
_PARAM = re.compile(r"<([^<>]+)>\s*\((\d+)\)")
CHAR_RELATIONS = ("CLOSE", "FACING", "HOLDS_RH", "HOLDS_LH", "INSIDE", "ON", "SITTING")

# EAI error codes (virtualhome_eval ExecutionInfo.assign_error_type) -> our categories.
ERROR_CATEGORY = {0: "wrong_order", 1: "missing_step", 2: "affordance", 3: "hallucination", 4: "additional_step",
                  5: "other"}


@dataclass(frozen=True)
class StepResult:
    """One executed line. `category` is "" on success, else a key of the error taxonomy (or "parsing")."""

    line: str
    ok: bool
    category: str = ""
    message: str = ""


@dataclass(frozen=True)
class Observation:
    """The agent's surroundings from the graph: its room, objects it is close to / faces / holds (class ids)."""

    room: str
    close: tuple[str, ...]
    facing: tuple[str, ...]
    holding: tuple[str, ...]
    states: tuple[str, ...] = field(default=())

    def text(self) -> str:
        held = ", ".join(self.holding) or "nothing"
        return (f"in {self.room}; holding {held}; close to {', '.join(self.close[:12]) or 'nothing'}; "
                f"facing {', '.join(self.facing[:6]) or 'nothing'}")


def _sim():
    """Import the simulator lazily (it is large) and silence its per-line logging."""
    from virtualhome_eval.simulation.evolving_graph import environment, execution, scripts

    logging.getLogger("virtualhome_eval").setLevel(logging.CRITICAL)
    return environment, execution, scripts


class VirtualHomeEnv:
    """A VirtualHome episode on one environment graph (dict with "nodes" and "edges")."""

    def __init__(self, graph: dict):
        environment, execution, _ = _sim()
        self._graph = environment.EnvironmentGraph(copy.deepcopy(graph))
        self._executor = execution.ScriptExecutor(self._graph, name_equivalence())
        self.char_id = next(n["id"] for n in graph["nodes"] if n["class_name"] == "character")
        self.reset()

    def reset(self) -> Observation:
        environment, _, _ = _sim()
        self._state = environment.EnvironmentState(self._graph, name_equivalence(), instance_selection=True)
        self.history: list[StepResult] = []
        self._dicts = [self._state.to_dict()]
        return self.observe()

    # ---- acting -----------------------------------------------------------------------------------
    def step(self, line: str) -> StepResult:
        """Execute one script line (`[ACTION] <name> (id) ...`)."""
        _, execution, scripts = _sim()
        from virtualhome_eval.simulation.evolving_graph.checker import TemporalOrderChecker

        line = line.strip()
        bad = self._check_line(line, scripts)
        if bad is not None:
            return self._record(bad)
        parsed = scripts.parse_script_line(line, len(self.history))
        info = execution.ExecutionInfo(eval_mode=True)
        states = self._executor.call_action_method(scripts.Script([parsed]), self._state, info, 0)
        nxt = next(states, None) if states is not None else None  # FIND returns None when nothing is close
        if nxt is None:
            if info.error_type is None:  # the executor found no node satisfying its checks
                info.assign_error_type("other")
            if info.error_type != 1 or info.missing_preconds:  # its checker indexes them: none would crash it
                info = TemporalOrderChecker(info, copy.deepcopy(self._dicts)).run_checker()
            category = ERROR_CATEGORY.get(info.get_error_type(), "other")
            return self._record(StepResult(line, False, category, info.get_error_string() or "not executable"))
        self._state = nxt
        self._dicts.append(nxt.to_dict())
        return self._record(StepResult(line, True))

    def _check_line(self, line: str, scripts) -> StepResult | None:
        m = _LINE.match(line)
        if m is None:
            return StepResult(line, False, "parsing", "expected '[ACTION] <name> (id) ...'")
        action = m.group("action").upper()
        if action not in scripts.Action.__members__:
            return StepResult(line, False, "hallucination", f"unknown VirtualHome action '{action}'")
        params = _PARAM.findall(line)
        want = scripts.Action[action].value[1]
        if len(params) != want:
            return StepResult(line, False, "argument_count", f"[{action}] takes {want} object(s), {len(params)} given")
        for name, ident in params:
            node = self._state.get_node(int(ident))
            if node is None:
                return StepResult(line, False, "hallucination", f"no object with id {ident} in the scene")
            if node.class_name != name.lower().replace(" ", "_"):
                return StepResult(line, False, "hallucination",
                                  f"object {ident} is a <{node.class_name}>, not a <{name}>")
        return None

    def _record(self, result: StepResult) -> StepResult:
        self.history.append(result)
        return result

    # ---- looking ----------------------------------------------------------------------------------
    def graph(self) -> dict:
        """The current environment graph as a dict (nodes with states, edges)."""
        return self._dicts[-1]

    def executed(self) -> tuple[str, ...]:
        return tuple(r.line for r in self.history if r.ok)

    def observe(self) -> Observation:
        g = self.graph()
        names = {n["id"]: f"{n['class_name']}.{n['id']}" for n in g["nodes"]}
        rooms = {n["id"] for n in g["nodes"] if n["category"] == "Rooms"}
        out: dict[str, list[str]] = {r: [] for r in CHAR_RELATIONS}
        for e in g["edges"]:
            if e["from_id"] == self.char_id and e["relation_type"] in out:
                out[e["relation_type"]].append(names[e["to_id"]])
        room = next((names[e["to_id"]] for e in g["edges"] if e["from_id"] == self.char_id
                     and e["relation_type"] == "INSIDE" and e["to_id"] in rooms), "nowhere")
        char = next(n for n in g["nodes"] if n["id"] == self.char_id)
        return Observation(room, tuple(sorted(set(out["CLOSE"]))), tuple(sorted(set(out["FACING"]))),
                           tuple(sorted(set(out["HOLDS_RH"] + out["HOLDS_LH"]))), tuple(char["states"]))
