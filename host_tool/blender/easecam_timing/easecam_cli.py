# Talking to the `easecam` host tool: the curve maths is easecam's, so the add-on only asks it.
# No bpy here, so this part also runs in a plain Python. Every failure becomes an EasecamError
# whose text is meant for the user (the operator shows it with self.report).
import json
import os
import subprocess
import tempfile

# How long one easecam call may take before the add-on gives up on it. A pull over a slow line
# copies whole takes, a curve is computed in well under a second.
CURVE_TIMEOUT_S = 60
PULL_TIMEOUT_S = 600


class EasecamError(Exception):
    """A failure the user can act on; str() is the message to show."""


class Curve:
    """A take's timing curve retimed to `frames` frames: cumulative[k] = P_k (P_0 = 0, P_F = 1)
    and the fitted keys (frame k, P, dP/dframe) of easecam's Hermite fit."""

    def __init__(self, name, frames, cumulative, fit_keys, fit_max_error):
        self.name = name
        self.frames = frames
        self.cumulative = cumulative
        self.fit_keys = fit_keys
        self.fit_max_error = fit_max_error


def _first_lines(text, count=3):
    lines = [line.strip() for line in text.splitlines() if line.strip()]
    return "; ".join(lines[:count])


def run(binary, args, library="", timeout_s=CURVE_TIMEOUT_S):
    """Runs `binary args...` (a list argv, no shell) and returns its standard output. The library,
    when given, reaches every easecam command through $EASECAM_LIBRARY, which all of them read."""
    env = dict(os.environ)
    if library:
        env["EASECAM_LIBRARY"] = library
    what = "easecam " + (args[0] if args else "")
    try:
        done = subprocess.run([binary] + list(args), stdin=subprocess.DEVNULL, capture_output=True,
                              text=True, errors="replace", timeout=timeout_s, env=env)
    except FileNotFoundError:
        raise EasecamError("the easecam program '%s' was not found: install easecam, or set its path in "
                           "Preferences > Add-ons > easecam timing" % binary) from None
    except PermissionError:
        raise EasecamError("the easecam program '%s' cannot be run (not executable): check its path in "
                           "Preferences > Add-ons > easecam timing" % binary) from None
    except subprocess.TimeoutExpired:
        raise EasecamError("%s did not finish within %d s and was stopped" % (what, timeout_s)) from None
    except OSError as e:
        raise EasecamError("could not run '%s': %s" % (binary, e.strerror or e)) from None
    if done.returncode != 0:
        said = _first_lines(done.stderr) or _first_lines(done.stdout)
        if done.returncode < 0:
            raise EasecamError("%s was killed by signal %d%s" % (what, -done.returncode,
                                                                  ": " + said if said else ""))
        # easecam's own message already starts "easecam <command>: ..."
        raise EasecamError(said or "%s failed (exit code %d) without a message" % (what, done.returncode))
    return done.stdout


def _number(value, what):
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise EasecamError("easecam curve wrote a curve the add-on cannot read: %s is not a number" % what)
    return float(value)


def curve(binary, take, frames, fps, tolerance, library=""):
    """The take's curve over `frames` scene frames at `fps`, with keys fitted within `tolerance`
    (fraction of the move), from `easecam curve TAKE --frames F --fps R --tolerance T --json-out`.
    TAKE is passed as the user gave it (a take id, a take folder, an analysis or curve JSON)."""
    with tempfile.TemporaryDirectory(prefix="easecam-blender-") as scratch:
        out = os.path.join(scratch, "curve.json")
        # "--" ends the options, so a take named like an option is still read as the TAKE.
        run(binary, ["curve", "--frames", str(frames), "--fps", repr(float(fps)), "--tolerance",
                     repr(float(tolerance)), "--json-out", out, "--", take], library)
        try:
            with open(out, encoding="utf-8") as f:
                j = json.load(f)
        except (OSError, ValueError) as e:
            raise EasecamError("easecam curve wrote no readable curve JSON: %s" % e) from None
    try:
        cumulative = [_number(v, "cumulative[%d]" % i) for i, v in enumerate(j["cumulative"])]
        keys = [(_number(k["frame"], "a key's frame"), _number(k["P"], "a key's P"),
                 _number(k["slope"], "a key's slope")) for k in j["fit"]["keys"]]
        max_error = _number(j["fit"]["max_error"], "fit.max_error")
        name = str(j.get("name", take))
    except (KeyError, TypeError) as e:
        raise EasecamError("easecam curve wrote a curve without %s (is the easecam program too old?)" % e) from None
    if len(cumulative) != frames + 1 or len(keys) < 2 or keys[0][0] != 0 or keys[-1][0] != frames:
        raise EasecamError("easecam curve answered with %d samples and %d keys for %d frames" %
                           (len(cumulative), len(keys), frames))
    return Curve(name, frames, cumulative, keys, max_error)


def pull_newest(binary, library="", port=""):
    """Pulls the newest take the designer did not reject from the appliance into the library and
    returns its take id, which easecam looks up in the same library (the preference, else
    easecam's own default). `easecam list --json` says which take it is (oldest first)."""
    link = ["--port", port] if port else []
    listing = run(binary, ["list", "--json"] + link, library)
    try:
        takes = json.loads(listing)
        kept = [t for t in takes if not t.get("rejected", False)]
    except (ValueError, AttributeError, TypeError) as e:
        raise EasecamError("easecam list --json printed something the add-on cannot read: %s" % e) from None
    if not kept:
        raise EasecamError("the appliance has no takes%s" % (" but rejected ones" if takes else ""))
    newest = kept[-1]
    take_id = str(newest.get("name") or newest.get("id"))
    run(binary, ["pull", take_id] + link, library, PULL_TIMEOUT_S)
    return take_id
