"""The command interface (seed 4.3): command strings -> calls -> one reply each."""

import pytest

from bas.defaults import default_world
from bas.interface import Interface, format_callback


@pytest.fixture
def iface(human):
    i = Interface(lambda fps: default_world(fps, {"human": human}))
    assert i.execute("init fps=10").line() == "ok 10"
    return i


def test_needs_init_and_unknown_commands(human):
    i = Interface(lambda fps: default_world(fps, {"human": human}))
    assert i.execute("advance").line() == "error no session: send 'init' first"
    assert (
        i.execute("advnce")
        .line()
        .startswith("error unknown command 'advnce'; did you mean advance?")
    )


def test_create_query_and_proximity(iface):
    assert iface.execute("create actor ann x=1 z=2 facing=90").ok
    assert iface.execute("create prop t table size=1,0.75,1 x=2.5 z=2").ok
    assert iface.execute("area bar 0 0 2 2 colour=1,0,0").ok
    assert iface.execute("advance").ok
    assert iface.execute("where ann").values == ["1.0000", "2.0000", "90.00"]
    assert iface.execute("near ann t 1.0").values == ["yes"]  # 1.5 m minus the table's radius
    assert iface.execute("near ann t 0.5").values == ["no"]
    assert iface.execute("who 0 2 3 2").values == ["ann"]
    assert iface.execute("who 0 5 3 5").values == []
    r = iface.execute("create actor ann")
    assert not r.ok and "already taken" in r.error
    r = iface.execute("create prop p thing size=1,-1,1")
    assert not r.ok and "positive" in r.error
    assert iface.execute("destroy t").ok and "t" not in iface.world.cast.props


def test_skills_callbacks_and_warnings(iface):
    iface.execute("create actor ann")
    r = iface.execute("skill ann nod process=5")
    assert r.line() == "ok process 5 end 12"
    r = iface.execute("bend ann l_tibia Z 20 4")
    assert r.ok and any("clamped to 0" in w for w in r.warnings)
    r = iface.execute("advance 13")  # frames 0..12: nod ends at frame 12
    assert [format_callback(c) for c in r.callbacks] == [
        "callback 6 ann bend_dof 4 ok",
        "callback 5 ann nod 12 ok",
    ]
    assert len(r.states) == 13 and r.values == ["13"]  # now: the next frame to compute
    r = iface.execute("skill ann nod_times times=two")
    assert not r.ok and "expects int" in r.error
    r = iface.execute("skill ann nod_times tims=2")
    assert not r.ok and "did you mean times" in r.error
    r = iface.execute("skill bob nod")
    assert not r.ok and "no actor 'bob'" in r.error
    r = iface.execute("skill ann nod 3")
    assert not r.ok and "takes no parameters" in r.error


def test_cancel_sends_a_failure_callback(iface):
    iface.execute("create actor ann")
    iface.execute("skill ann look_around process=9")
    iface.execute("advance 3")
    r = iface.execute("cancel ann")
    assert [format_callback(c) for c in r.callbacks] == [
        "callback 9 ann look_around 3 failed cancelled"
    ]


def test_camera_and_gesture(iface):
    r = iface.execute("camera top")
    assert not r.ok and r.error == (
        "no camera 'top' (cameras: none (create camera NAME eye=X,Y,Z))"
    )
    assert iface.execute("create camera main eye=6,4,6 target=0,1,0").ok
    assert iface.world.camera == "main"  # the first camera made is the active one
    assert iface.execute("create camera top eye=0,9,1 projection=parallel scale=3").ok
    assert iface.cameras["top"].projection == "parallel" and iface.cameras["top"].scale == 3
    iface.execute("create actor ann")
    assert iface.execute("camera top").ok and iface.world.camera == "top"
    r = iface.execute("camera tpo")
    assert not r.ok and "did you mean top" in r.error
    assert iface.execute("cameras").values == ["main", "top"]
    r = iface.execute("create camera top eye=1,1,1")
    assert not r.ok and "already taken" in r.error
    assert iface.execute("gesture ann r_arm_swing off").ok
    assert iface.world.cast.actor("ann").gestures["r_arm_swing"] is False
    assert not iface.execute("gesture ann tail_wag on").ok


def test_unknown_prop_kinds_are_refused_with_the_nearest(iface):
    r = iface.execute("create prop w widget")
    assert not r.ok and r.error.startswith(
        "unknown prop kind 'widget' (kinds: table, chair, stool, counter"
    )
    r = iface.execute("create prop t tabel")
    assert not r.ok and "unknown prop kind 'tabel'; did you mean table?" in r.error
    assert iface.world.cast.props == {}
