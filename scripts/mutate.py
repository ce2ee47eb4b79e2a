"""Mutation check of the safety-critical units: applies the mutants of scripts/mutants.json one at a
time and reports which the tests kill. Called by scripts/mutate.sh (see there for the options).

A mutant is one exact text of one source file of a library (a pipeline stage, or widgets/: the
session or the widgets library) and its replacement. Nothing in the source
tree or the warm build is changed: the mutated file is written to the scratch folder and compiled
there (with its own folder on the quote-include path, so its `#include "x.h"` still resolve) as
the unity batch it belongs to, that batch's include pointed at the copy; the library's archive is
copied with that batch's object replaced, and each test of the mutant's regex is relinked against the copy and run as ctest
would run it. A mutant is killed when a test fails or times out, survives when all pass, and
counts as no-compile when the mutated file does not compile (such a mutant should be rewritten)."""
import argparse
import collections
import glob
import hashlib
import json
import os
import re
import shlex
import shutil
import subprocess
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import gw_overlay  # noqa: E402


class Overlay:
    def __init__(self, root, build, scratch):
        self.root, self.build, self.scratch = root, build, scratch
        self.commands = {}

    def compile_command(self, obj):
        if obj not in self.commands:
            self.commands[obj] = shlex.split(gw_overlay.ninja_command(self.build, obj))
        return self.commands[obj]

    def library_of(self, rel_file):
        """(target folder, archive, source folder) in the warm build of the library that compiles
        rel_file: pipeline/<stage>/ is gw_<stage>; widgets/ is gw_widgets or gw_session (the one
        whose build holds the file)."""
        top = rel_file.split('/')[0]
        if top == 'pipeline':
            stage = rel_file.split('/')[1]
            return (f'pipeline/{stage}/CMakeFiles/gw_{stage}.dir', f'pipeline/{stage}/libgw_{stage}.a',
                    f'pipeline/{stage}')
        if top == 'widgets':
            src = os.path.join(self.root, rel_file)
            for lib in ('gw_widgets', 'gw_session'):
                tdir = f'widgets/CMakeFiles/{lib}.dir'
                own = f'{tdir}/{os.path.relpath(rel_file, "widgets")}.o'
                batches = glob.glob(os.path.join(self.build, tdir, 'Unity', '*.cxx'))
                # An object of the file alone counts only where ninja still builds it (a file
                # that moved between the libraries leaves its old object behind).
                known = subprocess.run(['ninja', '-C', self.build, '-t', 'query', own],
                                       capture_output=True).returncode == 0
                if known or any(f'#include "{src}"' in open(u).read() for u in batches):
                    return tdir, f'widgets/lib{lib}.a', 'widgets'
            raise RuntimeError(f'{rel_file} is in neither widgets library of the warm build {self.build}')
        raise RuntimeError(f'{rel_file}: mutants live in pipeline/ or widgets/')

    def object_of(self, rel_file):
        """(base object, [sources of its batch]) of a library source file in the warm build."""
        src = os.path.join(self.root, rel_file)
        tdir, _, sdir = self.library_of(rel_file)
        for unity in sorted(glob.glob(os.path.join(self.build, tdir, 'Unity', '*.cxx'))):
            included = re.findall(r'#include "([^"]+)"', open(unity).read())
            if src in included:
                return os.path.relpath(unity, self.build) + '.o', included
        return f'{tdir}/{os.path.relpath(rel_file, sdir)}.o', [src]

    def compile(self, base_cmd, source, out, extra=()):
        """base_cmd with its output, input and dependency file replaced; -Werror dropped (a
        mutant that only warns is still a mutant)."""
        words, skip = [], 0
        for w in base_cmd:
            if skip:
                skip -= 1
                continue
            if w in ('-o', '-c', '-MT', '-MF'):
                skip = 1
                continue
            if w in ('-MD', '-Werror'):
                continue
            words.append(w)
        words += list(extra) + ['-o', out, '-c', source]
        os.makedirs(os.path.dirname(out), exist_ok=True)
        p = subprocess.run(words, cwd=self.build, capture_output=True, text=True)
        return p.returncode == 0, p.stdout + p.stderr

    def mutant_archive(self, rel_file, mutated_text, tag, file_by_file=False):
        """Builds the library archive holding the mutant; returns (archive or None, compiler output).
        A file of a unity batch is compiled either as that batch again, its include pointed at
        the mutated copy (one compile, the headers parsed once), or, with file_by_file (for a
        batch many mutants share), alone beside the batch's other files compiled one by one once
        and kept while the warm build's batch object is older than them. ccache answers reruns."""
        stage = stage_of(rel_file)
        base_obj, batch = self.object_of(rel_file)
        if not os.path.exists(os.path.join(self.build, base_obj)):
            raise RuntimeError(f'{base_obj} is not in the warm build {self.build}')
        cmd = self.compile_command(base_obj)
        src = os.path.join(self.root, rel_file)
        msrc = os.path.join(self.scratch, 'src', rel_file)
        os.makedirs(os.path.dirname(msrc), exist_ok=True)
        with open(msrc, 'w') as f:
            f.write(mutated_text)
        unity = base_obj.endswith('.cxx.o')
        objs = []
        unit, mobj = msrc, os.path.join(self.scratch, 'obj', tag, os.path.basename(base_obj))
        if unity and file_by_file:
            base_mtime = os.path.getmtime(os.path.join(self.build, base_obj))
            for mate in batch:
                if mate == src:
                    continue
                out = os.path.join(self.scratch, 'mates', stage, os.path.basename(mate) + '.o')
                if not (os.path.exists(out) and os.path.getmtime(out) > base_mtime and
                        os.path.getmtime(out) > os.path.getmtime(mate)):
                    ok, log = self.compile(cmd, mate, out)
                    if not ok:
                        raise RuntimeError(f'{mate} does not compile alone:\n{log[-2000:]}')
                objs.append(out)
            mobj = os.path.join(self.scratch, 'obj', tag, os.path.basename(rel_file) + '.o')
        elif unity:
            text = open(os.path.join(self.build, base_obj[:-2])).read()
            text = text.replace(f'#include "{src}"', f'#include "{msrc}"', 1)
            unit = os.path.join(self.scratch, 'src', 'unity', tag, os.path.basename(base_obj[:-2]))
            os.makedirs(os.path.dirname(unit), exist_ok=True)
            with open(unit, 'w') as f:
                f.write(text)
        ok, log = self.compile(cmd, unit, mobj, ['-iquote', os.path.dirname(src)])
        if not ok:
            return None, log
        objs.append(mobj)
        lib_rel = self.library_of(rel_file)[1]
        lib = os.path.join(self.scratch, 'lib', lib_rel)
        os.makedirs(os.path.dirname(lib), exist_ok=True)
        shutil.copyfile(os.path.join(self.build, lib_rel), lib)
        if unity and file_by_file:
            subprocess.run(['ar', 'd', lib, os.path.basename(base_obj)], check=True)
        # A member of the same name (the batch, or a file built alone) is replaced.
        subprocess.run(['ar', 'rs', lib] + objs, check=True, capture_output=True)
        return lib, ''


def stage_of(rel_file):
    """The stage a mutant is counted under: pipeline/<stage>/..., or widgets."""
    parts = rel_file.split('/')
    return parts[1] if parts[0] == 'pipeline' else parts[0]


def load_mutants(path, root):
    data = json.load(open(path))
    ids = set()
    for m in data:
        for key in ('id', 'file', 'find', 'replace', 'tests'):
            if key not in m:
                raise SystemExit(f'{path}: mutant {m.get("id", "?")} has no "{key}"')
        if m['id'] in ids:
            raise SystemExit(f'{path}: mutant id {m["id"]} is used twice')
        ids.add(m['id'])
        if not os.path.exists(os.path.join(root, m['file'])):
            raise SystemExit(f'{path}: mutant {m["id"]}: {m["file"]} does not exist')
    return data


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument('--root', required=True)
    ap.add_argument('--build', required=True)
    ap.add_argument('--scratch', required=True)
    ap.add_argument('--mutants', required=True)
    ap.add_argument('--only', default='', help='regex on mutant ids')
    ap.add_argument('--stage', default='', help='only the mutants of this stage')
    ap.add_argument('--check', action='store_true',
                    help='only check that every mutant text occurs once; build nothing')
    a = ap.parse_args()
    root, build, scratch = (os.path.abspath(x) for x in (a.root, a.build, a.scratch))
    mutants = load_mutants(a.mutants, root)
    if a.only:
        mutants = [m for m in mutants if re.search(a.only, m['id'])]
    if a.stage:
        mutants = [m for m in mutants if stage_of(m['file']) == a.stage]

    bad = []
    for m in mutants:
        n = open(os.path.join(root, m['file'])).read().count(m['find'])
        if n != 1:
            bad.append(f'{m["id"]}: its text occurs {n} times in {m["file"]}')
    if bad:
        print('mutants to rewrite:\n  ' + '\n  '.join(bad))
        return 2
    if a.check:
        print(f'{len(mutants)} mutants, each text found once')
        return 0

    tests = gw_overlay.ctest_tests(build)
    needed = {}
    for m in mutants:
        chosen = [n for n in sorted(tests) if re.fullmatch(m['tests'], n)]
        if not chosen:
            print(f'{m["id"]}: its test regex {m["tests"]!r} matches no test')
            return 2
        needed[m['id']] = chosen
    all_tests = sorted({t for c in needed.values() for t in c})
    targets = sorted({tests[t]['target'] for t in all_tests})
    print(f'warm build: bringing {len(targets)} test executables up to date', flush=True)
    subprocess.run(['cmake', '--build', build, '-j', os.environ.get('JOBS', '2'), '--target']
                   + targets, check=True, stdout=subprocess.DEVNULL)

    # Baselines: each test must pass unmutated; its time sets its timeout. Kept while the binary
    # is unchanged.
    bfile = os.path.join(scratch, 'baseline.json')
    os.makedirs(scratch, exist_ok=True)
    base = json.load(open(bfile)) if os.path.exists(bfile) else {}
    for t in all_tests:
        binary = tests[t]['command'][0]
        stamp = os.path.getmtime(binary)
        if t in base and base[t]['stamp'] == stamp:
            continue
        status, secs, out = gw_overlay.run_test(tests[t], binary,
                                                os.path.join(scratch, 'tmp', t), 900)
        base[t] = {'stamp': stamp, 'status': status, 'seconds': secs}
        print(f'baseline {t}: {status} ({secs:.1f} s)', flush=True)
        if status != 'pass':
            print(out[-1500:])
        json.dump(base, open(bfile, 'w'), indent=1)
    broken = [t for t in all_tests if base[t]['status'] != 'pass']
    if broken:
        print(f'tests failing without a mutant: {broken}; fix them first')
        return 2

    overlay = Overlay(root, build, scratch)
    # Batches shared by several mutants are rebuilt file by file (see mutant_archive).
    per_batch = collections.Counter(overlay.object_of(m['file'])[0] for m in mutants)
    results = []
    wall = time.time()
    for i, m in enumerate(mutants, 1):
        t0 = time.time()
        text = open(os.path.join(root, m['file'])).read().replace(m['find'], m['replace'], 1)
        tag = hashlib.sha1(m['id'].encode()).hexdigest()[:10]
        lib, log = overlay.mutant_archive(m['file'], text, tag,
                                           per_batch[overlay.object_of(m['file'])[0]] >= 4)
        t_build = time.time() - t0
        stage = stage_of(m['file'])
        r = {'id': m['id'], 'stage': stage, 'file': m['file']}
        if lib is None:
            r['result'] = 'no-compile'
            r['detail'] = log[-600:]
        else:
            r['result'] = 'survived'
            order = sorted(needed[m['id']], key=lambda t: base[t]['seconds'])
            linked = set()  # one link of an executable serves its other tests
            for t in order:
                target = tests[t]['target']
                binary = os.path.join(scratch, 'bin', target)
                if target not in linked:
                    ok, out = gw_overlay.relink(build, target, binary,
                                                {overlay.library_of(m['file'])[1]: lib})
                    if not ok:
                        raise RuntimeError(f'link of {target} failed:\n{out[-2000:]}')
                    linked.add(target)
                timeout = max(30.0, 4 * base[t]['seconds'] + 15)
                status, secs, out = gw_overlay.run_test(tests[t], binary,
                                                        os.path.join(scratch, 'tmp', t), timeout)
                if status != 'pass':
                    fns = gw_overlay.failing_functions(out)
                    r['result'] = 'killed'
                    r['detail'] = f'{t}' + (f' ({", ".join(fns[:3])})' if fns else f' ({status})')
                    break
        r['seconds'] = round(time.time() - t0, 1)
        r['compile_seconds'] = round(t_build, 1)
        results.append(r)
        print(f'[{i}/{len(mutants)}] {r["result"].upper():10s} {m["id"]:40s} {r["seconds"]:6.1f} s'
              f' (compile {t_build:4.1f} s)'
              f'  {r.get("detail", "") if r["result"] != "no-compile" else ""}', flush=True)
        if r['result'] == 'no-compile':
            print('    ' + r['detail'].strip().replace('\n', '\n    ')[-600:])
    json.dump(results, open(os.path.join(scratch, 'results.json'), 'w'), indent=1)

    per = collections.OrderedDict()
    for r in results:
        per.setdefault(r['stage'], collections.Counter())[r['result']] += 1
    print(f'\n{"stage":12s} {"mutants":>7s} {"killed":>7s} {"survived":>8s} {"no-compile":>10s}')
    total = collections.Counter()
    for s, c in per.items():
        total.update(c)
        print(f'{s:12s} {sum(c.values()):7d} {c["killed"]:7d} {c["survived"]:8d} {c["no-compile"]:10d}')
    print(f'{"all":12s} {sum(total.values()):7d} {total["killed"]:7d} {total["survived"]:8d}'
          f' {total["no-compile"]:10d}')
    scored = total['killed'] + total['survived']
    score = 100.0 * total['killed'] / scored if scored else 0.0
    print(f'score: {total["killed"]}/{scored} killed = {score:.1f}% '
          f'(no-compile mutants not counted); wall {time.time() - wall:.0f} s')
    survivors = [r['id'] for r in results if r['result'] == 'survived']
    if survivors:
        print('survivors: ' + ', '.join(survivors))
    return 0


if __name__ == '__main__':
    sys.exit(main())
