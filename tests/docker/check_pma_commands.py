#!/usr/bin/env python3
"""Checks that the container files name only subcommands and options that `pma` has.

Usage: check_pma_commands.py PMA FILE...

Each FILE is a Dockerfile (its ENTRYPOINT and CMD), a compose file (each service's entrypoint and command, with
${VAR:-default} replaced by the default; a service without an entrypoint runs the image's, `pma`), a shell script
(its `pma SUB ...` lines and its `compose run ... SERVICE ARGS` lines, resolved through the compose file given
before it) or a Markdown file (its `pma SUB ...` and `docker-compose run ... SERVICE ARGS` lines in code blocks;
`--section "TITLE"` before it limits it to that section). Every subcommand must be listed by `pma --help`, and every
option must appear in `pma SUB --help`; `fastdds discovery` options are checked against `fast-discovery-server
--help` when it is installed. Prints one line per violation, naming the file, the line and the option; exit 1 when
there is one, 0 otherwise.
"""
import json
import re
import shlex
import shutil
import subprocess
import sys

OPTION = re.compile(r"(?<![\w-])(--?[A-Za-z][\w-]*)")
VARIABLE = re.compile(r"\$\{(\w+)(?::?-([^}]*))?\}")
help_cache = {}
checked = []


def help_text(command):
    key = tuple(command)
    if key not in help_cache:
        result = subprocess.run(command + ["--help"], capture_output=True, text=True, timeout=30)
        help_cache[key] = (result.returncode, result.stdout + result.stderr)
    return help_cache[key]


def options_of(command):
    """The option names a help text lists (lines that start with an option)."""
    _, text = help_text(command)
    names = set()
    for line in text.splitlines():
        stripped = line.strip()
        # "-d,--domain INT=0   text" (CLI11) or "-i  --server-id  text" (fast-discovery-server)
        for segment in stripped.split("  ") if stripped.startswith("-") else []:
            if not segment.strip().startswith("-"):
                break
            names.update(OPTION.findall(segment))
    return names


def subcommands_of(command):
    _, text = help_text(command)
    names, inside = set(), False
    for line in text.splitlines():
        if line.startswith("Subcommands:"):
            inside = True
        elif inside and re.match(r"^  \S", line):
            names.add(line.split()[0])
        elif inside and line and not line.startswith(" "):
            inside = False
    return names


def check_pma(pma, args, where, errors):
    """args: what follows `pma`."""
    if not args:
        return
    command, rest = [pma], list(args)
    while rest and not rest[0].startswith("-"):
        subs = subcommands_of(command)
        if not subs:
            break
        if rest[0] not in subs:
            errors.append(f"{where}: `pma {' '.join(args)}`: no subcommand '{rest[0]}' (pma has {sorted(subs)})")
            return
        command.append(rest.pop(0))
    known = options_of(command) | {"-h", "--help"}
    for token in rest:
        if token == "--":
            break
        if re.match(r"^-\d", token) or not token.startswith("-"):
            continue
        name = token.split("=", 1)[0]
        if name not in known:
            label = " ".join(["pma"] + command[1:])
            errors.append(f"{where}: `{label}` has no option '{name}'")


def check_fastdds(args, where, errors):
    if args[:1] != ["discovery"]:
        errors.append(f"{where}: `fastdds {' '.join(args)}`: only `fastdds discovery` is expected")
        return
    server = shutil.which("fast-discovery-server")
    if server is None:
        return
    known = options_of([server]) | {"-h", "--help"}
    for token in args[1:]:
        if token.startswith("-") and token.split("=", 1)[0] not in known:
            errors.append(f"{where}: `fastdds discovery` has no option '{token}'")


def substitute(text):
    return VARIABLE.sub(lambda m: m.group(2) if m.group(2) is not None else "", text)


def flow_list(lines, i):
    """The JSON flow list that starts on line i (it may span lines) and the index after it."""
    text = lines[i].split(":", 1)[1].strip()
    j = i
    while text.count("[") > text.count("]") and j + 1 < len(lines):
        j += 1
        text += " " + lines[j].strip()
    return json.loads(substitute(text)), j + 1


def check_command(pma, argv, where, errors):
    if not argv:
        return
    checked.append(where)
    if argv[0] == "pma":
        check_pma(pma, argv[1:], where, errors)
    elif argv[0] == "fastdds":
        check_fastdds(argv[1:], where, errors)
    else:
        errors.append(f"{where}: runs '{argv[0]}', expected pma or fastdds")


def compose_services(path):
    """{service: {entrypoint, command: (list, line), line}} from a compose file written with flow lists; a
    service merging an x- anchor (`<<: *name`) inherits what the anchor sets."""
    lines = open(path, encoding="utf-8").read().splitlines()
    services, anchors, section, target = {}, {}, None, None
    i = 0
    while i < len(lines):
        line = lines[i]
        top = re.match(r"^([\w-]+):(?:\s*&(\w+))?", line)
        if top:
            section, target = top.group(1), None
            if top.group(2):
                target = anchors.setdefault(top.group(2), {"line": i + 1})
        elif section == "services" and re.match(r"^  [\w-]+:\s*$", line):
            target = services.setdefault(line.strip()[:-1], {"line": i + 1})
        merge = re.match(r"^\s+<<:\s*\*(\w+)", line)
        if merge and target is not None:
            for k, v in anchors.get(merge.group(1), {}).items():
                target.setdefault(k, v)
        key = re.match(r"^\s+(entrypoint|command):\s*\[", line)
        if key:
            value, after = flow_list(lines, i)
            if target is not None:
                target[key.group(1)] = (value, i + 1)
            i = after
            continue
        i += 1
    return services


def check_compose(pma, path, errors):
    services = compose_services(path)
    for name, spec in services.items():
        entrypoint = spec.get("entrypoint", (["pma"], spec["line"]))[0]
        command, line = spec.get("command", ([], spec["line"]))
        check_command(pma, entrypoint + command, f"{path}:{line} (service {name})", errors)
    return services


def check_dockerfile(pma, path, errors):
    entrypoint, cmd = ["pma"], []
    for number, line in enumerate(open(path, encoding="utf-8"), 1):
        m = re.match(r"^(ENTRYPOINT|CMD)\s+(\[.*\])\s*$", line)
        if m:
            value = json.loads(m.group(2))
            if m.group(1) == "ENTRYPOINT":
                entrypoint, where = value, f"{path}:{number}"
            else:
                cmd = value
                check_command(pma, entrypoint + cmd, f"{path}:{number}", errors)


def shell_words(text):
    text = re.split(r"\s(?:\|\||&&|[|;&]|>>?|2>)\s?|\s[<>]\S|\s>\"", text)[0]
    try:
        return shlex.split(text, comments=True)
    except ValueError:
        return text.split()


def check_lines(pma, path, lines, services, errors):
    """`pma SUB ...` lines and `compose run ... SERVICE ARGS` lines of a script or of Markdown code blocks."""
    for number, line in lines:
        joined = line
        if re.match(r"^\s*(#|(log|pass|fail|die|echo|printf)\b)", joined):
            continue  # a comment or a message, not a command
        for m in re.finditer(r"(?:^|[\s'\"(`])pma ([a-z].*)", joined):
            words = shell_words("pma " + m.group(1))
            # "pma simulate's ISE" is prose (quoted output), "pma simulat ..." a command with a wrong name
            if len(words) > 1 and re.match(r"^[a-z][a-z-]*$", words[1]):
                check_command(pma, words, f"{path}:{number}", errors)
        m = re.match(r"^\s*(fastdds discovery\b.*)", joined)
        if m:
            check_command(pma, shell_words(m.group(1)), f"{path}:{number}", errors)
        m = re.search(r"(?:docker-compose|compose)\b(.*?)(?<![-\w])run\s+(.*)", joined)
        if m and services is not None:
            words = shell_words(m.group(2))
            while words and words[0].startswith("-"):
                flag = words.pop(0)
                if flag in ("-e", "--name", "-u", "-w", "-v", "-l", "--entrypoint"):
                    words = words[1:]
            if not words or words[0] not in services:
                continue
            spec = services[words[0]]
            entrypoint = spec.get("entrypoint", (["pma"], 0))[0]
            args = words[1:] if words[1:] else spec.get("command", ([], 0))[0]
            check_command(pma, entrypoint + args, f"{path}:{number} (docker-compose run {words[0]})", errors)


def continued(text_lines):
    """Joins backslash-continued lines; yields (first line number, text)."""
    out, buffer, start = [], "", 0
    for number, line in text_lines:
        if not buffer:
            start = number
        if line.rstrip().endswith("\\"):
            buffer += line.rstrip()[:-1] + " "
            continue
        out.append((start, buffer + line))
        buffer = ""
    return out


def markdown_lines(path, section):
    lines, inside_code, in_section = [], False, section is None
    for number, line in enumerate(open(path, encoding="utf-8"), 1):
        if line.startswith("## ") and section is not None:
            in_section = line[3:].strip() == section
        if line.lstrip().startswith("```"):
            inside_code = not inside_code
            continue
        if inside_code and in_section:
            lines.append((number, line.rstrip("\n")))
    return continued(lines)


def main(argv):
    if len(argv) < 3:
        print(__doc__)
        return 2
    pma, errors, services, section = argv[1], [], None, None
    code, text = help_text([pma])
    if code != 0:
        print(f"{pma} --help failed: {text}")
        return 2
    args = iter(argv[2:])
    for path in args:
        if path == "-v":
            continue
        if path == "--section":
            section = next(args)
            continue
        if path.endswith((".yml", ".yaml")):
            services = check_compose(pma, path, errors)
        elif "Dockerfile" in path.rsplit("/", 1)[-1]:
            check_dockerfile(pma, path, errors)
        elif path.endswith(".md"):
            check_lines(pma, path, markdown_lines(path, section), services, errors)
            section = None
        else:
            numbered = list(enumerate(open(path, encoding="utf-8").read().splitlines(), 1))
            check_lines(pma, path, continued(numbered), services, errors)
    for e in errors:
        print(e)
    if "-v" in argv:
        print("\n".join(checked))
    print(f"check_pma_commands: {len(checked)} command lines checked, {len(errors)} unknown subcommand or option(s)")
    return 1 if errors else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
