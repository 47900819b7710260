"""The bad-input corpus through the Python API: each raises its own ``WipError`` subclass.

The same cases as ``tests/test_bad_inputs.py`` (:data:`bad_inputs.cases.BAD_INPUTS`),
called as a library user would: ``load_parameters``, ``load_wip``,
``load_trajectory`` and the replay's robot check, ``InitialState.check``,
``SimulationOptions``, ``get_scenario``, ``run_check``. The exception must be
the documented class (never a bare assertion, a numpy, yourdfpy or Pinocchio
error) and its message must name the file or field and what is valid, as
the command line prints it.
"""

from __future__ import annotations

from pathlib import Path

import pytest
from bad_inputs.cases import BAD_INPUTS, CORPUS, make_trajectory_files

import wip_pin

#: Cases that exist only on the command line (an argparse value, an option
#: the API does not have, an output path), with the reason.
COMMAND_LINE_ONLY = {
    "option_too_many_steps",
    "state_overflowing_speed",
    "option_infinite_torque_limit",
    "option_negative_value_as_flag",
    "option_output_directory_missing",
    "option_output_given_twice",
}
#: Fragments that only the command line adds (argparse's wording).
ARGPARSE_FRAGMENTS = ("argument --", "invalid int value", "--help")

API_CASES = [case for case in BAD_INPUTS if case.api is not None]

#: The command line names the option that set a value; the API names its field.
API_FIELD_NAMES = {
    "'--alpha0'": "'alpha'",
    "'--duration'": "'duration'",
    "'--dt'": "'dt'",
    "'--torque-limit'": "'torque_limit'",
    "'--v-ref'": "'reference.forward_velocity'",
}


@pytest.fixture(scope="module")
def trajectory_dir(tmp_path_factory) -> Path:
    directory = tmp_path_factory.mktemp("trajectories")
    make_trajectory_files(directory)
    return directory


def test_only_command_line_inputs_lack_an_api_case():
    assert {case.id for case in BAD_INPUTS if case.api is None} == COMMAND_LINE_ONLY


@pytest.mark.parametrize("case", API_CASES, ids=lambda case: case.id)
def test_bad_input_raises_the_packages_own_exception(case, trajectory_dir):
    def path(argument: str) -> Path:
        prefix, _, rest = argument.partition("/")
        return {"CORPUS": CORPUS, "TRAJ": trajectory_dir}[prefix] / rest if rest else trajectory_dir

    with pytest.raises(wip_pin.WipError) as info:
        case.api(path)
    error = info.value
    assert type(error) is case.error, (case.id, type(error))
    message = str(error)
    assert "\n" not in message
    for fragment in case.fragments:
        if any(fragment.startswith(word) for word in ARGPARSE_FRAGMENTS):
            continue
        for option, field in API_FIELD_NAMES.items():
            fragment = fragment.replace(option, field)
        assert fragment in message, (case.id, fragment, message)


def test_every_exception_class_has_one_root():
    classes = {case.error for case in BAD_INPUTS}
    assert all(issubclass(c, wip_pin.WipError) for c in classes)
    assert len(classes) >= 6  # parameter, parameter file, URDF, state, choice, trajectory, output errors


def _default_wip() -> wip_pin.WipModel:
    return wip_pin.load_wip(wip_pin.WipParameters.default())


#: Bad input that only the Python API can receive: (id, call, exception, message fragments).
API_ONLY = [
    (
        "configuration_nan",
        lambda: _default_wip().configuration(alpha=float("nan")),
        wip_pin.StateError,
        ("'alpha' = nan", "a finite number"),
    ),
    (
        "configuration_text",
        lambda: _default_wip().configuration(theta="0.1"),
        wip_pin.StateError,
        ("'theta' = '0.1'", "a real number"),
    ),
    (
        "configuration_convention",
        lambda: _default_wip().configuration(wheel_angles="abs"),
        wip_pin.ChoiceError,
        ("'abs'", "valid are absolute, relative"),
    ),
    (
        "unknown_basis",
        lambda: wip_pin.compute_distribution_basis(_default_wip(), _default_wip().configuration(), "paper"),
        wip_pin.ChoiceError,
        ("'paper'", "valid are body, case1, case2"),
    ),
    (
        "with_values_typo",
        lambda: wip_pin.WipParameters.default().with_values(body_mas=2.0),
        wip_pin.ParameterError,
        ("'body_mas'", "one of the fields body_mass"),
    ),
    (
        "from_dict_nan",
        lambda: wip_pin.WipParameters.from_dict({**wip_pin.WipParameters.default().to_dict(), "gravity": float("nan")}),
        wip_pin.ParameterError,
        ("'gravity' = nan", "a finite number"),
    ),
    (
        "load_wip_gravity",
        lambda: wip_pin.load_wip(wip_pin.build_urdf(wip_pin.WipParameters.default()), gravity=float("inf")),
        wip_pin.ParameterError,
        ("'gravity' = inf", "a finite number > 0"),
    ),
    (
        "urdf_text_without_links",
        lambda: wip_pin.load_wip('<robot name="empty"/>'),
        wip_pin.UrdfError,
        ("<URDF text>", "no links"),
    ),
    (
        "reduced_accelerations_text",
        lambda: _default_wip().reduced_accelerations(0.1, "fast", 0.0, 0.0, 0.0, 0.0),
        wip_pin.StateError,
        ("'alpha_dot' = 'fast'", "a real number"),
    ),
    (
        "simulate_through_the_ground",
        lambda: wip_pin.simulate(_default_wip(), wip_pin.InitialState(alpha=2.0), wip_pin.SimulationOptions(1.0)),
        wip_pin.StateError,
        ("'alpha' = 2.0", "where the body clears the ground"),
    ),
]


@pytest.mark.parametrize(("call", "error", "fragments"), [c[1:] for c in API_ONLY], ids=[c[0] for c in API_ONLY])
def test_bad_input_only_the_api_receives(call, error, fragments):
    with pytest.raises(wip_pin.WipError) as info:
        call()
    assert type(info.value) is error
    for fragment in fragments:
        assert fragment in str(info.value), (fragment, str(info.value))
