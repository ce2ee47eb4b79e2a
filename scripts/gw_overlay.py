"""Relinks tests of a warm Ninja build against replacement stage libraries, without touching that
build: the mutation run (scripts/mutate.sh) swaps one stage's archive for a copy holding one
mutated object, the coverage run (scripts/coverage.sh) swaps every stage's archive for the
--coverage one of build-cov. The warm build's test objects are reused as they are; only the links
and the changed objects are redone, in a scratch folder of the caller's choosing."""
import json
import os
import re
import shlex
import signal
import subprocess
import time


def ninja_command(build, target):
    """The last command ninja would run to make `target` (its compile or its link)."""
    out = subprocess.run(['ninja', '-C', build, '-t', 'commands', '-s', target],
                         check=True, capture_output=True, text=True).stdout.strip().splitlines()
    if not out:
        raise RuntimeError(f'ninja knows no command for {target} in {build}')
    return out[-1]


def ctest_tests(build, regex=None):
    """The registered tests of `build` (name -> command, working folder, environment, and the
    executable target that holds the test: a folder's tests share one, tests/CMakeLists.txt)."""
    args = ['ctest', '--show-only=json-v1']
    if regex:
        args += ['-R', regex]
    data = json.loads(subprocess.run(args, cwd=build, check=True, capture_output=True,
                                     text=True).stdout)
    tests = {}
    for t in data.get('tests', []):
        props = {p['name']: p['value'] for p in t.get('properties', [])}
        env = {}
        for kv in props.get('ENVIRONMENT', []):
            k, _, v = kv.partition('=')
            env[k] = v
        tests[t['name']] = {'command': t['command'], 'target': os.path.basename(t['command'][0]),
                            'cwd': props.get('WORKING_DIRECTORY', build), 'env': env}
    return tests


def stage_archives(build):
    """stage name -> archive path relative to the build folder (pipeline/<s>/libgw_<s>.a)."""
    out = {}
    pipeline = os.path.join(build, 'pipeline')
    for s in sorted(os.listdir(pipeline)):
        rel = f'pipeline/{s}/libgw_{s}.a'
        if os.path.exists(os.path.join(build, rel)):
            out[s] = rel
    return out


def relink(build, target, out_path, archives, extra_flags=()):
    """Links the test executable `target` of `build` into out_path with each relative archive
    path in `archives` (dict rel -> absolute replacement) swapped. Returns (ok, output)."""
    cmd = ninja_command(build, f'tests/{target}')
    words = shlex.split(cmd.replace(': && ', '', 1).rsplit(' && :', 1)[0])
    new = []
    i = 0
    while i < len(words):
        w = words[i]
        if w == '-o':
            new += ['-o', out_path]
            i += 2
            continue
        new.append(archives.get(w, w))
        i += 1
    compiler = new[0]
    new = [compiler] + list(extra_flags) + new[1:]
    os.makedirs(os.path.dirname(out_path), exist_ok=True)
    p = subprocess.run(new, cwd=build, capture_output=True, text=True)
    return p.returncode == 0, p.stdout + p.stderr


def run_test(info, binary, scratch_tmp, timeout, extra_env=None):
    """Runs one test as ctest would (`binary` in place of its executable), its scratch folder
    moved to scratch_tmp.
    Returns (status, seconds, output): status is 'pass', 'fail' or 'timeout'."""
    env = dict(os.environ)
    env.update(info['env'])
    env['GW_TEST_TMP'] = scratch_tmp
    env.setdefault('QT_QPA_PLATFORM', 'offscreen')
    if extra_env:
        env.update(extra_env)
    os.makedirs(scratch_tmp, exist_ok=True)
    cmd = [binary] + info['command'][1:]
    if info['target'].endswith('_gui_tests'):
        cmd = ['xvfb-run', '-a', '-s', '-noreset -screen 0 1600x1200x24'] + cmd
    start = time.time()
    p = subprocess.Popen(cmd, cwd=info['cwd'], env=env, stdout=subprocess.PIPE,
                         stderr=subprocess.STDOUT, text=True, start_new_session=True)
    try:
        out, _ = p.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        os.killpg(p.pid, signal.SIGKILL)  # the test and the peers it started
        out, _ = p.communicate()
        return 'timeout', time.time() - start, out or ''
    try:
        os.killpg(p.pid, signal.SIGKILL)  # peers a test left running
    except ProcessLookupError:
        pass
    status = 'pass' if p.returncode == 0 else 'fail'
    return status, time.time() - start, out


def failing_functions(output):
    """The QtTest functions an output reports as failed (FAIL!  : Class::function(...))."""
    return sorted(set(re.findall(r'FAIL!\s*:\s*\S+::(\w+)', output)))
