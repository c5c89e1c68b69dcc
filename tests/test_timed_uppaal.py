import re
import xml.etree.ElementTree as ET

import pytest

from des_robot.analysis.timed import Edge, Location, Network, TimedAutomaton, parse_query
from des_robot.analysis.timed.uppaal import to_uppaal_xml

CHANNELS = {"go": "binary", "tick": "broadcast"}
VARIABLES = {"n": (0, 3, 1)}
CONSTANTS = {"LIMIT": 7}


def network() -> Network:
    # two automata with a local clock of the same name (qualified in the clock space), a
    # shared clock, both channel kinds, a bounded variable, a constant, urgent and committed
    a = TimedAutomaton(
        "A", clocks=["x"], initial="idle",
        locations=[Location("idle"), Location("busy", invariant="x <= LIMIT && g < 20"),
                   Location("hurry", urgent=True)],
        edges=[Edge("idle", "busy", guard="n < 3 && g >= 1", sync="go!", reset=["x"],
                    update="n = n + 1"),
               Edge("busy", "hurry", guard="x > 2 && x - g <= 4", sync="tick!"),
               Edge("hurry", "idle", guard="x == 5", update="n = 0, g = 0")])
    b = TimedAutomaton(
        "B", clocks=["x"], initial="wait",
        locations=[Location("wait"), Location("now", committed=True)],
        edges=[Edge("wait", "now", sync="go?", update="n -= 1"),
               Edge("now", "wait", sync="tick?"), Edge("wait", "wait", sync="tick?")])
    return Network([a, b], clocks=["g"], channels=CHANNELS, variables=VARIABLES,
                   constants=CONSTANTS)


def read_back(text: str) -> Network:
    """The network an UPPAAL XML file describes, read with des-robot's own label parser."""
    root = ET.fromstring(text)
    shared = re.findall(r"clock ([\w, ]+);", root.findtext("declaration"))
    automata = []
    for t in root.iter("template"):
        decl = t.findtext("declaration") or ""
        clocks = [c.strip() for c in re.findall(r"clock ([\w, ]+);", decl)[0].split(",")] \
            if "clock" in decl else []
        names = {}
        locations = []
        for loc in t.iter("location"):
            names[loc.get("id")] = loc.findtext("name")
            locations.append(Location(loc.findtext("name"),
                                      invariant=loc.findtext("label[@kind='invariant']") or "",
                                      urgent=loc.find("urgent") is not None,
                                      committed=loc.find("committed") is not None))
        edges = [Edge(names[tr.find("source").get("ref")], names[tr.find("target").get("ref")],
                      guard=tr.findtext("label[@kind='guard']") or "",
                      sync=tr.findtext("label[@kind='synchronisation']"),
                      update=tr.findtext("label[@kind='assignment']") or "",
                      label=tr.findtext("label[@kind='comments']") or "")
                 for tr in t.iter("transition")]
        automata.append(TimedAutomaton(t.findtext("name"), locations,
                                       names[t.find("init").get("ref")], edges, clocks))
    return Network(automata, clocks=[c.strip() for c in shared[0].split(",")] if shared else (),
                   channels=CHANNELS, variables=VARIABLES)


def test_the_xml_has_one_template_per_automaton_with_its_locations_and_labels():
    root = ET.fromstring(to_uppaal_xml(network()))
    assert root.tag == "nta"
    decl = root.findtext("declaration").splitlines()
    assert decl == ["const int LIMIT = 7;", "clock g;", "chan go;", "broadcast chan tick;",
                    "int[0,3] n = 1;"]
    templates = root.findall("template")
    assert [t.findtext("name") for t in templates] == ["A", "B"]
    assert [t.findtext("declaration") for t in templates] == ["clock x;", "clock x;"]
    a, b = templates
    assert [loc.findtext("name") for loc in a.iter("location")] == ["idle", "busy", "hurry"]
    busy = a.findall("location")[1]
    assert busy.findtext("label[@kind='invariant']") == "x <= 7 && g < 20"
    assert [loc.find("urgent") is not None for loc in a.iter("location")] == [False, False, True]
    assert [loc.find("committed") is not None for loc in b.iter("location")] == [False, True]
    ids = [loc.get("id") for t in templates for loc in t.iter("location")]
    assert len(set(ids)) == len(ids) == 5
    assert a.find("init").get("ref") == a.find("location").get("id")
    first = a.find("transition")
    assert first.find("source").get("ref") == ids[0]
    assert first.find("target").get("ref") == ids[1]
    assert {lab.get("kind"): lab.text for lab in first.iter("label")} == {
        "guard": "g >= 1 && n < 3", "synchronisation": "go!", "assignment": "x = 0, n = n + 1",
        "comments": "idle->busy"}
    assert len(b.findall("transition")) == 3
    assert root.findtext("system") == "system A, B;"
    assert root.find("queries") is None


def test_the_text_escapes_what_xml_must_escape():
    text = to_uppaal_xml(network())
    assert text.startswith('<?xml version="1.0" encoding="utf-8"?>\n<!DOCTYPE nta PUBLIC')
    assert "x &lt;= 7 &amp;&amp; g &lt; 20" in text
    assert "x <= 7" not in text


def test_guards_invariants_and_updates_read_back_to_the_same_compiled_network():
    net = network()
    again = read_back(to_uppaal_xml(net))
    assert again.clock_names == net.clock_names == ("g", "A.x", "B.x")
    for mine, theirs in zip(net.automata, again.automata, strict=True):
        assert theirs.locations == mine.locations
        assert theirs.initial == mine.initial
        assert [(e.source, e.target, set(e.guard), e.var_guard, e.channel, e.send, e.resets,
                 e.updates) for e in theirs.edges] == \
               [(e.source, e.target, set(e.guard), e.var_guard, e.channel, e.send, e.resets,
                 e.updates) for e in mine.edges]


def test_queries_are_written_in_uppaals_syntax_with_local_clocks_through_their_process():
    net = network()
    text = to_uppaal_xml(net, ["sup{A.busy}: A.x", "E<> B.now && n == 0",
                               "A[] !A.hurry || g >= 1", "A.busy --> A.idle within 9",
                               parse_query(net, "sup{A.busy && g > 2}: g")])
    qs = ET.fromstring(text).findall("queries/query")
    assert [q.findtext("formula") for q in qs] == [
        "sup{A.busy}: A.x", "E<> B.now && n == 0", "A[] !A.hurry || g >= 1",
        "(A.busy) --> (A.idle)", "sup{A.busy && g > 2}: g"]
    assert qs[0].findtext("comment") == "sup{A.busy}: A.x"
    assert "within 9" in qs[3].findtext("comment")
    assert "observer" in qs[3].findtext("comment")


def test_a_local_clock_with_a_unique_name_is_qualified_in_queries_only():
    lamp = TimedAutomaton("lamp", clocks=["y"], initial="off",
                          locations=[Location("off"), Location("on", invariant="y < 4")],
                          edges=[Edge("off", "on", reset=["y"]),
                                 Edge("on", "off", guard="y > 1")])
    net = Network([lamp])
    root = ET.fromstring(to_uppaal_xml(net, ["sup{lamp.on}: y", "E<> lamp.on && y > 3",
                                             "E<> false || deadlock"]))
    assert root.find("template/location/label").text == "y < 4"
    assert [q.findtext("formula") for q in root.iter("query")] == [
        "sup{lamp.on}: lamp.y", "E<> lamp.on && lamp.y > 3", "E<> deadlock"]


def test_names_uppaal_would_not_read_are_refused_by_name():
    net = Network([TimedAutomaton("system", [Location("int"), Location("ok")], "ok")])
    with pytest.raises(ValueError, match=r"\['system', 'int'\] are not UPPAAL identifiers"):
        to_uppaal_xml(net)


def test_a_query_that_does_not_parse_is_refused_naming_it():
    with pytest.raises(ValueError, match=r"query 'E<> A\.nowhere'"):
        to_uppaal_xml(network(), ["E<> A.nowhere"])
