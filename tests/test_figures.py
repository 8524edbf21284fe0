"""controllers.figures: the saved file is whole, and nothing is left behind on failure."""

import pytest

from controllers.figures import pyplot, save_figure


def test_save_writes_a_png_and_no_temporary(tmp_path):
    plt = pyplot()
    fig, ax = plt.subplots()
    ax.plot([0, 1], [1, 0])
    out = save_figure(fig, tmp_path / "line.png")
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert [p.name for p in tmp_path.iterdir()] == ["line.png"]
    assert not plt.fignum_exists(fig.number)  # closed


def test_failed_save_keeps_the_old_file(tmp_path):
    plt = pyplot()
    old = tmp_path / "fig.xyz"
    old.write_bytes(b"old")
    fig, _ = plt.subplots()
    with pytest.raises(ValueError, match="xyz"):  # matplotlib: format 'xyz' is not supported
        save_figure(fig, old)
    assert old.read_bytes() == b"old"
    assert [p.name for p in tmp_path.iterdir()] == ["fig.xyz"]
