"""Behaviour trees beyond the importer's limits raise ValueError from Python as the CLI refuses
them (docs/nav2.md "Limits"); a 10,000-level tree crashed the interpreter (SIGSEGV) before."""

import pytest

import replan


def nested(n):
    return (
        '<root><BehaviorTree ID="M">' + "<Inverter>" * n + "<ComputePathToPose/>"
        + "</Inverter>" * n + "</BehaviorTree></root>"
    )


def fan_out(levels):
    trees = [
        f'<BehaviorTree ID="T{i}"><Sequence><SubTree ID="T{i + 1}"/>'
        f'<SubTree ID="T{i + 1}"/></Sequence></BehaviorTree>'
        for i in range(levels)
    ]
    return (
        '<root main_tree_to_execute="T0">' + "".join(trees)
        + f'<BehaviorTree ID="T{levels}"><ComputePathToPose/></BehaviorTree></root>'
    )


@pytest.mark.parametrize(
    "name, xml, message",
    [
        ("deep.xml", nested(10_000), "nested deeper than 64 levels"),
        ("fan.xml", fan_out(40), "more than 1048576 nodes after SubTree expansion"),
        (
            "undef.xml",
            '<root><BehaviorTree ID="M"><SubTree ID="Planning"/></BehaviorTree></root>',
            '<SubTree ID="Planning">',
        ),
    ],
)
def test_trees_beyond_the_limits_raise_value_error(tmp_path, name, xml, message):
    tree = tmp_path / name
    tree.write_text(xml)
    with pytest.raises(ValueError, match=r"^strategy") as e:
        replan.evaluate(f"bt:{tree}", seeds=[0], map=9)
    assert message in str(e.value) and name in str(e.value)
    assert "\n" not in str(e.value)


def test_devices_are_not_read():
    with pytest.raises(ValueError, match="/dev/urandom: not a regular file"):
        replan.evaluate("bt:/dev/urandom", seeds=[0], map=9)


def test_a_tree_at_the_depth_limit_runs(tmp_path):
    # 63 Inverters put the planner at level 64, the deepest the importer takes.
    tree = tmp_path / "limit.xml"
    tree.write_text(nested(63))
    r = replan.evaluate(f"bt:{tree}", seeds=[0], map=9)
    assert r.summary[0]["episodes"] == 1
