from __future__ import annotations

import json

import numpy as np
import pytest

from tests.log.test_destination import names_of
from tests.verify.builders import bump_response, write_csv, write_ride_log
from tractor_ride_ros.verify.cli import main

T = np.arange(0.0, 10.0 + 1e-9, 0.01)


def _log(path, scale=1.0, delay=0.0):
    response = bump_response(T, scale, delay)
    return write_ride_log(
        path,
        T,
        roll=response["roll"],
        pitch=response["pitch"],
        vertical=response["vertical_acceleration"],
    )


@pytest.fixture(scope="module")
def logs(tmp_path_factory):
    folder = tmp_path_factory.mktemp("logs")
    return {
        "reference": _log(folder / "reference.mcap"),
        "close": _log(folder / "close.mcap", scale=0.97),
        "far": _log(folder / "far.mcap", scale=0.8),
        "late": _log(folder / "late.mcap", delay=0.2),
    }


def test_a_close_candidate_passes_with_exit_status_zero(logs, capsys):
    assert main([str(logs["reference"]), str(logs["close"])]) == 0
    out = capsys.readouterr().out
    assert "Diff. (%)" in out and "NRMSE (%)" in out and "Corr." in out
    assert "Roll angle" in out and "deg" in out
    assert "3.00" in out
    assert "Verdict: PASS" in out


def test_a_distant_candidate_fails_with_exit_status_one(logs, capsys):
    assert main([str(logs["reference"]), str(logs["far"])]) == 1
    assert "Verdict: FAIL" in capsys.readouterr().out


def test_the_threshold_option_moves_the_verdict(logs):
    assert main([str(logs["reference"]), str(logs["close"]), "--threshold", "2.5"]) == 1
    assert main([str(logs["reference"]), str(logs["far"]), "--threshold", "25"]) == 0


def test_a_late_candidate_passes_the_papers_criterion_alone_but_fails_the_defaults(
    logs, tmp_path, capsys
):
    out = tmp_path / "late.json"
    args = [str(logs["reference"]), str(logs["late"]), "--window", "0", "9", "--json", str(out)]
    args.append("--overwrite")  # the same JSON file, four times
    paper_only = ["--nrmse-threshold", "off", "--min-correlation", "off"]
    assert main([*args, *paper_only]) == 0
    data = _strict_json(out)
    assert data["nrmse_threshold_percent"] is None and data["min_correlation"] is None
    assert all(signal["nrmse_percent"] > 50 for signal in data["signals"])
    assert "Criteria: RMS difference <= 5 % (the paper's)\n" in capsys.readouterr().out
    assert main(args) == 1
    printed = capsys.readouterr().out
    assert "Criteria: RMS difference <= 5 % (the paper's), NRMSE <= 30 %, correlation >= 0.9" in (
        printed
    )
    assert "Failed: roll: NRMSE " in printed and " % > 30 %" in printed
    data = _strict_json(out)
    assert data["nrmse_threshold_percent"] == 30.0 and data["min_correlation"] == 0.9
    assert all(not signal["passed"] and signal["failures"] for signal in data["signals"])
    assert main([*args, "--nrmse-threshold", "20", "--min-correlation", "off"]) == 1
    assert main([*args, "--time-offset", "-0.2", "--nrmse-threshold", "1"]) == 0


def test_json_holds_si_values_with_their_units_and_no_degrees(logs, tmp_path):
    out = tmp_path / "result.json"
    assert main([str(logs["reference"]), str(logs["close"]), "--json", str(out)]) == 0
    data = json.loads(out.read_text())
    assert data["passed"] is True
    assert data["threshold_percent"] == 5.0
    roll = next(signal for signal in data["signals"] if signal["name"] == "roll")
    assert roll["unit"] == "rad" and roll["display_unit"] == "deg"
    assert roll["display_scale"] == pytest.approx(180.0 / np.pi)
    assert not any(key.endswith("_deg") for key in roll)  # degrees only where people read them
    assert roll["percentage_difference_percent"] == pytest.approx(3.0, abs=1e-6)
    assert roll["peak_reference_time_s"] == pytest.approx(1.6 + 0.2, abs=0.05)


def test_plots_and_a_markdown_report_are_written(logs, tmp_path):
    plots, report = tmp_path / "plots", tmp_path / "report.md"
    args = [str(logs["reference"]), str(logs["close"]), "--plots", str(plots)]
    assert main([*args, "--report", str(report)]) == 0
    for name in ("roll", "pitch", "vertical_acceleration"):
        assert (plots / f"{name}.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    text = report.read_text()
    assert "| Response | Unit | RMS ref. | RMS cand. | Diff. (%) | NRMSE (%) | Corr. |" in text
    assert "](plots/roll.png)" in text


def test_a_csv_reference_in_trucksim_units_compares_with_a_log(logs, tmp_path, capsys):
    response = bump_response(T[::3])
    export = write_csv(
        tmp_path / "trucksim.csv",
        {
            "Time": T[::3] * 1000.0,
            "Roll": np.degrees(response["roll"]),
            "Pitch": np.degrees(response["pitch"]),
            "AAz": response["vertical_acceleration"] / 9.80665,
        },
    )
    args = [
        str(export),
        str(logs["close"]),
        "--reference-columns",
        "time=Time,roll=Roll,pitch=Pitch,vertical_acceleration=AAz",
        "--reference-units",
        "time=ms,roll=deg,pitch=deg,vertical_acceleration=g",
    ]
    assert main(args) == 0
    assert "3.00" in capsys.readouterr().out


def test_a_truncated_log_is_verified_with_a_warning(logs, tmp_path, capsys):
    data = logs["reference"].read_bytes()
    cut = tmp_path / "cut.mcap"
    cut.write_bytes(data[: len(data) * 3 // 4])
    status = main([str(logs["reference"]), str(cut), "--signals", "roll", "--min-overlap", "50"])
    err = capsys.readouterr().err
    assert status in (0, 1)
    assert "warning" in err and "cut.mcap" in err
    assert err.count("is truncated") == 1


def _bad(tmp_path, logs):
    nan_csv = tmp_path / "nan.csv"
    nan_csv.write_text("time,roll\n0.0,0.0\n0.01,nan\n0.02,0.0\n")
    binary = tmp_path / "binary.bin"
    binary.write_bytes(bytes(range(256)) * 4)
    late_csv = write_csv(tmp_path / "late.csv", {"time": T + 100.0, "roll": np.zeros_like(T)})
    ref = str(logs["reference"])
    return {
        "missing file": ([ref, str(tmp_path / "absent.mcap")], "absent.mcap: no such file"),
        "not an mcap or csv": ([ref, str(binary)], "binary.bin: not a CSV text file"),
        "missing signal": ([ref, str(nan_csv), "--signals", "pitch"], "no column 'pitch'"),
        "no overlap": ([ref, str(late_csv), "--signals", "roll"], "has no overlap"),
        "nan": ([ref, str(nan_csv), "--signals", "roll"], "'roll' is nan"),
        "bad mapping": (
            [ref, str(nan_csv), "--candidate-columns", "roll"],
            "not of the form NAME=VALUE",
        ),
        "mapping for mcap": ([ref, ref, "--candidate-columns", "roll=x"], "CSV inputs only"),
        "bad threshold": ([ref, ref, "--threshold", "-1"], "--threshold"),
        "non-numeric threshold": ([ref, ref, "--threshold", "five"], "'five' is not a number"),
        "unknown signal": ([ref, ref, "--signals", "yaw"], "unknown signal 'yaw'"),
        "bad window": ([ref, ref, "--window", "5", "1"], "START must be before END"),
        "missing map file": (
            [ref, str(nan_csv), "--candidate-map", str(tmp_path / "nomap.yaml")],
            "nomap.yaml: cannot read",
        ),
    }


BAD_CASES = [
    "missing file",
    "not an mcap or csv",
    "missing signal",
    "no overlap",
    "nan",
    "bad mapping",
    "mapping for mcap",
    "bad threshold",
    "non-numeric threshold",
    "unknown signal",
    "bad window",
    "missing map file",
]


@pytest.mark.parametrize("case", BAD_CASES)
def test_bad_input_exits_with_two_and_a_message_naming_the_problem(case, logs, tmp_path, capsys):
    args, message = _bad(tmp_path, logs)[case]
    assert main(args) == 2
    err = capsys.readouterr().err
    assert message in err
    assert "Traceback" not in err


def _strict_json(path):
    """Parse JSON as the standard has it: NaN and Infinity are no JSON numbers."""

    def refuse(constant):
        raise AssertionError(f"{path} holds {constant}, which is not JSON")

    return json.loads(path.read_text(encoding="utf-8"), parse_constant=refuse)


@pytest.mark.parametrize(
    ("columns", "bad_column"),
    [
        ({"roll": 1e200}, "roll"),
        ({"roll": -1e200}, "roll"),
        ({"vertical_acceleration": 1e200}, "vertical_acceleration"),
        ({"tire_load_axle2_left": 1e200}, "tire_load_axle2_left"),
    ],
)
def test_a_value_no_vehicle_shows_is_refused_naming_file_line_and_column(
    logs, tmp_path, capsys, columns, bad_column
):
    time = np.arange(0.0, 10.0 + 1e-9, 0.01)
    data = {"time": time, **bump_response(time)}
    for axle in (1, 2, 3):
        for side in ("left", "right"):
            data[f"tire_load_axle{axle}_{side}"] = np.full_like(time, 16_000.0)
    for column, value in columns.items():
        data[column] = data[column].copy()
        data[column][500] = value
    export = write_csv(tmp_path / "export.csv", data)
    signals = "ltr" if bad_column.startswith("tire_load") else bad_column
    out = tmp_path / "result.json"
    args = [str(export), str(logs["reference"]), "--signals", signals, "--json", str(out)]
    assert main(args) == 2
    err = capsys.readouterr().err
    assert f"export.csv: line 502: column {bad_column!r}: " in err
    assert "is beyond what a vehicle shows" in err
    assert "Traceback" not in err and "JSON" not in err
    assert not out.exists()


def test_a_log_holding_a_value_no_vehicle_shows_is_refused_naming_signal_and_time(
    tmp_path, capsys
):
    response = bump_response(T)
    response["vertical_acceleration"][300] = 1e200
    garbage = write_ride_log(
        tmp_path / "garbage.mcap",
        T,
        roll=response["roll"],
        pitch=response["pitch"],
        vertical=response["vertical_acceleration"],
    )
    assert main([str(_log(tmp_path / "reference.mcap")), str(garbage)]) == 2
    err = capsys.readouterr().err
    assert "garbage.mcap: signal 'vertical_acceleration' at t = 3 s: 1e+200 m/s^2" in err


def test_every_number_in_the_json_is_finite_for_extreme_but_physical_inputs(tmp_path):
    # A reference of 1e-150 rad against 1 rad: the percentages are huge, but numbers.
    tiny = write_csv(tmp_path / "tiny.csv", {"time": T, "roll": np.full_like(T, 1e-150)})
    large = write_csv(tmp_path / "large.csv", {"time": T, "roll": np.full_like(T, 1.0)})
    out = tmp_path / "result.json"
    assert main([str(tiny), str(large), "--signals", "roll", "--json", str(out)]) == 1
    (roll,) = _strict_json(out)["signals"]
    assert roll["percentage_difference_percent"] == pytest.approx(1e152, rel=1e-9)
    assert roll["correlation"] is None  # both constant: undefined, null


def test_a_map_or_csv_that_is_not_utf8_text_is_refused_naming_it(logs, tmp_path, capsys):
    latin1_csv = tmp_path / "latin1.csv"
    latin1_csv.write_bytes("time,roll,Höhe\n0.0,0.0,1.0\n".encode("latin-1"))
    latin1_map = tmp_path / "latin1.yaml"
    latin1_map.write_bytes("columns: {roll: Höhe}\n".encode("latin-1"))
    csv = write_csv(tmp_path / "ok.csv", {"time": T, "roll": np.zeros_like(T)})
    ref = str(logs["reference"])
    cases = {
        "/bin/ls: not UTF-8 text": [str(csv), ref, "--reference-map", "/bin/ls"],
        "latin1.yaml: not UTF-8 text": [str(csv), ref, "--reference-map", str(latin1_map)],
        "latin1.csv: not a CSV text file": [str(latin1_csv), ref, "--signals", "roll"],
        "ls: not a ": ["/bin/ls", ref, "--signals", "roll"],
    }
    for message, args in cases.items():
        assert main(args) == 2, message
        err = capsys.readouterr().err
        assert message in err
        assert "Traceback" not in err and "UnicodeDecodeError" not in err


def test_a_csv_with_a_byte_order_mark_reads_like_one_without(logs, tmp_path, capsys):
    plain = write_csv(tmp_path / "plain.csv", {"time": T, **bump_response(T)})
    marked = tmp_path / "marked.csv"
    marked.write_bytes(b"\xef\xbb\xbf" + plain.read_bytes())
    outputs = []
    for export in (plain, marked):
        assert main([str(export), str(logs["close"])]) == 0
        outputs.append(capsys.readouterr().out.replace(str(export), "EXPORT"))
    assert outputs[0] == outputs[1]


def test_a_column_named_twice_is_refused_when_it_is_read(logs, tmp_path, capsys):
    export = tmp_path / "twice.csv"
    export.write_text(
        "time,roll,pitch,roll,note,note\n0.0,0.1,0.0,0.2,a,b\n0.01,0.1,0.0,0.2,a,b\n"
    )
    assert main([str(export), str(logs["reference"]), "--signals", "roll"]) == 2
    err = capsys.readouterr().err
    assert (
        "twice.csv: line 1: column 'roll' for signal 'roll' appears 2 times (columns 2, 4)" in err
    )
    # 'note' is never read, so its repetition is harmless; 'pitch' is read from column 3.
    assert main([str(export), str(export), "--signals", "pitch"]) == 0


def _two_steps_log(path):
    """A log of two messages per topic: 0.1 s of a 10 s run."""
    time = np.array([0.0, 0.1])
    zeros = np.zeros(2)
    return write_ride_log(path, time, roll=zeros, pitch=zeros, vertical=zeros)


def test_a_candidate_covering_little_of_the_reference_is_refused_unless_allowed(
    logs, tmp_path, capsys
):
    ref = str(logs["reference"])
    two = _two_steps_log(tmp_path / "two.mcap")
    response = bump_response(T[:231])
    short = write_ride_log(  # 2.3 s of a 10 s run
        tmp_path / "short.mcap",
        T[:231],
        roll=response["roll"],
        pitch=response["pitch"],
        vertical=response["vertical_acceleration"],
    )
    data = logs["close"].read_bytes()
    killed = tmp_path / "killed.mcap"
    killed.write_bytes(data[: len(data) // 4])  # what a killed run leaves
    for candidate, share in ((two, "0.1 s covers 1.0 %"), (short, "2.3 s covers 23.0 %")):
        assert main([ref, str(candidate), "--signals", "roll"]) == 2
        err = capsys.readouterr().err
        assert f"signal 'roll': the compared window 0 to {share} of the reference's 0 to 10 s" in (
            err
        )
        assert "less than the 90 % required" in err
    assert main([ref, str(killed), "--signals", "roll"]) == 2
    assert "less than the 90 % required" in capsys.readouterr().err
    assert main([ref, str(short), "--signals", "roll", "--min-overlap", "20"]) == 0
    printed = capsys.readouterr().out
    assert "Compared window: 0 to 2.3 s, 231 samples, 23.0 % of the reference's 0 to 10 s" in (
        printed
    )
    # A window compares a part on purpose: the share is of the reference inside it.
    assert main([ref, str(short), "--signals", "roll", "--window", "1.5", "2"]) == 0
    assert "100.0 % of the reference's 1.5 to 2 s" in capsys.readouterr().out


def test_the_compared_window_is_always_printed_and_in_the_json(logs, tmp_path, capsys):
    out = tmp_path / "result.json"
    assert main([str(logs["reference"]), str(logs["close"]), "--json", str(out)]) == 0
    printed = capsys.readouterr().out
    assert "Compared window: 0 to 10 s, 1001 samples, 100.0 % of the reference's 0 to 10 s" in (
        printed
    )
    data = _strict_json(out)
    assert data["min_overlap_percent"] == 90.0
    assert {s["overlap_percent"] for s in data["signals"]} == {100.0}
    assert {(s["reference_start_s"], s["reference_end_s"]) for s in data["signals"]} == {
        (0.0, 10.0)
    }


@pytest.mark.parametrize("value", ["101", "-5", "lots"])
def test_a_min_overlap_that_is_not_a_share_is_refused(logs, value, capsys):
    ref = str(logs["reference"])
    assert main([ref, ref, "--min-overlap", value]) == 2
    assert "--min-overlap" in capsys.readouterr().err


@pytest.mark.parametrize("how", ["itself", "symlink", "hard link"])
@pytest.mark.parametrize("option", ["--json", "--report"])
def test_no_output_is_ever_written_onto_an_input_even_with_overwrite(
    logs, tmp_path, capsys, how, option
):
    candidate = tmp_path / "cand.mcap"
    candidate.write_bytes(logs["close"].read_bytes())
    before = candidate.read_bytes()
    target = names_of(candidate, how)
    args = [str(logs["reference"]), str(candidate), option, str(target), "--overwrite"]
    assert main(args) == 2
    err = capsys.readouterr().err
    assert f"{option}: {target} is the input {candidate} itself; not writing onto an input" in err
    assert candidate.read_bytes() == before


def test_a_plot_or_report_onto_a_mapping_file_is_refused(logs, tmp_path, capsys):
    export = write_csv(tmp_path / "export.csv", {"Time": T, "Roll": np.zeros_like(T)})
    mapping = tmp_path / "map.yaml"
    mapping.write_text("columns: {time: Time, roll: Roll}\n")
    args = [str(export), str(logs["reference"]), "--signals", "roll"]
    args += ["--reference-map", str(mapping), "--report", str(mapping), "--overwrite"]
    assert main(args) == 2
    assert "is the input" in capsys.readouterr().err
    assert mapping.read_text() == "columns: {time: Time, roll: Roll}\n"


def test_existing_outputs_are_refused_before_anything_is_read_unless_overwrite(
    logs, tmp_path, capsys
):
    json_file, report, plots = tmp_path / "r.json", tmp_path / "r.md", tmp_path / "plots"
    plots.mkdir()
    (plots / "pitch.png").write_bytes(b"mine")
    json_file.write_text("mine")
    ref, close = str(logs["reference"]), str(logs["close"])
    cases = {
        "--json": [ref, close, "--json", str(json_file)],
        "--plots (pitch.png)": [ref, close, "--plots", str(plots)],
        "--report": [
            ref,
            tmp_path / "missing.mcap",
            "--report",
            str(report),
            "--json",
            str(report),
        ],
    }
    for option, args in cases.items():
        assert main([str(arg) for arg in args]) == 2
        err = capsys.readouterr().err
        assert err.startswith(f"ride_verify: error: {option}")
        reason = "the same file as --json" if option == "--report" else "exists already"
        assert reason in err
        assert option == "--report" or err.endswith("not overwriting; --overwrite replaces it\n")
    assert json_file.read_text() == "mine" and (plots / "pitch.png").read_bytes() == b"mine"
    assert sorted(p.name for p in plots.iterdir()) == ["pitch.png"] and not report.exists()
    args = [ref, close, "--json", str(json_file), "--plots", str(plots), "--overwrite"]
    assert main(args) == 0
    assert _strict_json(json_file)["passed"] is True
    assert (plots / "pitch.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_a_linked_output_is_replaced_itself_with_overwrite_never_its_target(logs, tmp_path):
    precious, link = tmp_path / "precious.json", tmp_path / "latest.json"
    precious.write_text("precious")
    link.symlink_to(precious)
    args = [str(logs["reference"]), str(logs["close"]), "--json", str(link)]
    assert main(args) == 2
    assert main([*args, "--overwrite"]) == 0
    assert not link.is_symlink() and _strict_json(link)["passed"] is True
    assert precious.read_text() == "precious"
