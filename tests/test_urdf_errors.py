"""Bad URDF input: one line on stderr naming the file, exit status 2, nothing written."""
import pytest
from talon_robotics.derive.cli import main

LINK = '<link name="{0}"><inertial><mass value="1"/><inertia ixx="0.1" iyy="0.1" izz="0.1" ixy="0" iyz="0" ixz="0"/></inertial></link>'


def joint(name, parent, child, kind="revolute", extra=""):
    return (f'<joint name="{name}" type="{kind}"><parent link="{parent}"/><child link="{child}"/>'
            f'<axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/>{extra}</joint>')


def robot(*parts):
    return '<robot name="bad">' + "".join(parts) + "</robot>"


TWO = [LINK.format("a"), LINK.format("b"), LINK.format("c")]
CASES = {
    "mimic": (robot(*TWO, joint("j1", "a", "b"), joint("j2", "b", "c", extra='<mimic joint="j1"/>')), [],
              "joint 'j2': a mimic joint"),
    "several leaves": (robot(*TWO, joint("j1", "a", "b"), joint("j2", "a", "c")), [], "2 leaf links"),
    "unknown link": (robot(*TWO, joint("j1", "a", "b"), joint("j2", "b", "c")), ["--tip", "nowhere"],
                     "--tip: unknown link 'nowhere'"),
    "floating on the path": (robot(*TWO, joint("j1", "a", "b", "floating"), joint("j2", "b", "c")), [],
                             "joint 'j1': a floating joint on the path"),
    "planar on the path": (robot(*TWO, joint("j1", "a", "b", "planar"), joint("j2", "b", "c")), [],
                           "joint 'j1': a planar joint on the path"),
    "malformed XML": ('<robot name="bad"><link name="a"></robot>', [], "malformed XML at line 1"),
    "missing parent": (robot(*TWO, '<joint name="j1" type="revolute"><child link="b"/></joint>'), [],
                       "joint 'j1': missing <parent"),
    "unknown parent": (robot(*TWO, joint("j1", "zz", "b"), joint("j2", "b", "c")), [],
                       "parent link 'zz' is not a <link>"),
    "closed loop": (robot(*TWO, joint("j1", "a", "b"), joint("j2", "b", "c"), joint("j3", "a", "c")), [],
                    "two parent joints"),
    "non-physical inertia": (robot('<link name="a"/>', '<link name="b"><inertial><mass value="1"/><inertia ixx="0.01" '
                                   'iyy="0.35" izz="0.1" ixy="0" iyz="0" ixz="0"/></inertial></link>',
                                   joint("j1", "a", "b")), [], "triangle inequality"),
    # massless links between dependent axes: M(q) singular at every pose, both joints named
    "coaxial revolute joints": (robot('<link name="a"/>', '<link name="b"/>', LINK.format("c"), joint("j1", "a", "b"),
                                      joint("j2", "b", "c", extra='<origin xyz="0 0 0.2"/>')), [],
                                "joints j1, j2: their motions combine to move no mass"),
    "parallel prismatic joints": (robot('<link name="a"/>', '<link name="b"/>', '<link name="m"/>', LINK.format("c"),
                                        joint("j1", "a", "b", "prismatic"), joint("f", "b", "m", "fixed"),
                                        joint("j2", "m", "c", "prismatic", extra='<origin rpy="0 0 1"/>')), [],
                                  "joints j1, j2: their motions combine to move no mass"),
}


@pytest.mark.parametrize("case", CASES)
def test_bad_urdf_is_one_line_exit_2_nothing_written(case, tmp_path, capsys):
    text, options, words = CASES[case]
    path = tmp_path / "bad.urdf"
    path.write_text(text)
    out = tmp_path / "out"
    assert main([str(path), "--out", str(out), "-q", *options]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith(f"derive: error: {path}"), err
    assert words in err, err
    assert not out.exists()


def test_non_physical_inertia_warns_with_the_flag(tmp_path, capsys):
    path = tmp_path / "puma_like.urdf"
    path.write_text(CASES["non-physical inertia"][0])
    assert main([str(path), "--out", str(tmp_path / "out"), "--inertia-check", "warn"]) == 0
    captured = capsys.readouterr()
    assert "derive: warning:" in captured.err and "triangle inequality" in captured.err
    assert (tmp_path / "out" / "bad_model.py").exists()


def test_urdf_given_as_yaml_says_so_briefly(tmp_path, capsys):
    """A 20 kB URDF named .yaml: one line, no echo of the file."""
    path = tmp_path / "arm.yaml"
    path.write_text(robot(*TWO, joint("j1", "a", "b"), joint("j2", "b", "c")) + "<!--" + "x" * 20000 + "-->")
    assert main([str(path), "--out", str(tmp_path / "out"), "-q"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and len(err) < 400 and "a URDF must be named *.urdf" in err


def test_long_values_are_clipped(tmp_path, capsys):
    path = tmp_path / "arm.yaml"
    path.write_text("name: arm\ndh: standard\ngravity: " + "y" * 5000 + "\njoints: []\n")
    assert main([str(path), "--out", str(tmp_path / "out"), "-q"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and len(err) < 500 and "(5002 characters)" in err
