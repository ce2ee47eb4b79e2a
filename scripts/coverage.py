"""Runs the tests against the --coverage stage libraries of build-cov and prints gcovr's line and
branch coverage per stage (pipeline/<stage>). Called by scripts/coverage.sh, which builds those
libraries first; see there for the options."""
import argparse
import collections
import glob
import json
import os
import subprocess
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import gw_overlay  # noqa: E402


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument('--root', required=True)
    ap.add_argument('--build', required=True, help='warm build whose test objects are reused')
    ap.add_argument('--cov', required=True, help='coverage build (its stage libraries)')
    ap.add_argument('--tests', default='', help='ctest regex of the tests to run (default all)')
    ap.add_argument('--gui', action='store_true', help='run the _gui_tests too (Xvfb)')
    ap.add_argument('--full', action='store_true',
                    help='tests were built in the coverage build itself: run its binaries')
    ap.add_argument('--report-only', action='store_true', help='only read the .gcda files again')
    ap.add_argument('--no-reset', action='store_true',
                    help='keep the counters of an earlier run (add this run\'s tests to them)')
    ap.add_argument('--jobs', default='2')
    a = ap.parse_args()

    build, cov = os.path.abspath(a.build), os.path.abspath(a.cov)
    tests = gw_overlay.ctest_tests(cov if a.full else build, a.tests or None)
    if not a.gui:
        tests = {n: t for n, t in tests.items() if not n.endswith('_gui_test')}
    names = sorted(tests)
    failed = []
    if not a.report_only:
        if not a.full:
            # The warm build's test objects must be current: build them there (a no-op when so).
            subprocess.run(['nice', '-n', '15', 'cmake', '--build', build, '-j', a.jobs,
                            '--target'] + sorted({tests[n]['target'] for n in names}), check=True)
        if not a.no_reset:
            for g in glob.glob(os.path.join(cov, '**', '*.gcda'), recursive=True):
                os.remove(g)
        archives = {rel: os.path.join(cov, rel)
                    for rel in gw_overlay.stage_archives(cov).values()}
        start = time.time()
        linked = {}  # executable -> whether its link worked (a folder's tests share one)
        for i, n in enumerate(names, 1):
            target = tests[n]['target']
            if a.full:
                binary = os.path.join(cov, 'tests', target)
            else:
                binary = os.path.join(cov, 'cov-tests', target)
                if target not in linked:
                    ok, out = gw_overlay.relink(build, target, binary, archives, ['--coverage'])
                    linked[target] = ok
                    if not ok:
                        print(f'[{i}/{len(names)}] {target}: LINK FAILED\n{out[-1500:]}', flush=True)
                if not linked[target]:
                    failed.append(n)
                    continue
            # -O0 with counters is several times slower: QtTest's 5-minute limit per test
            # function is raised (the campaign test's shards ran past it).
            status, secs, out = gw_overlay.run_test(tests[n], binary,
                                                    os.path.join(cov, 'tmp', n), 1800,
                                                    {'QTEST_FUNCTION_TIMEOUT': '1800000'})
            print(f'[{i}/{len(names)}] {n}: {status} ({secs:.0f} s)', flush=True)
            if status != 'pass':
                failed.append(n)
                print(out[-1500:], flush=True)
        print(f'tests run in {time.time() - start:.0f} s; not passing: {failed or "none"}')

    summary = os.path.join(cov, 'coverage-summary.json')
    subprocess.run(['gcovr', '--root', a.root, '--object-directory', cov,
                    '--filter', os.path.join(a.root, 'pipeline') + '/',
                    '--exclude-throw-branches', '--exclude-unreachable-branches',
                    '--exclude-directories', r'.*/CMakeFiles/[0-9.]+/.*',
                    '-j', a.jobs, '--json-summary', summary, '--json-summary-pretty'],
                   check=True, cwd=a.root)
    per = collections.defaultdict(lambda: [0, 0, 0, 0])
    files = json.load(open(summary))['files']
    for f in files:
        parts = f['filename'].split('/')
        if len(parts) < 3 or parts[0] != 'pipeline':
            continue
        s = per[parts[1]]
        s[0] += f['line_covered']
        s[1] += f['line_total']
        s[2] += f['branch_covered']
        s[3] += f['branch_total']
    print(f'\n{"stage":14s} {"lines":>17s} {"branches":>19s}')
    tot = [0, 0, 0, 0]
    for stage in sorted(per):
        s = per[stage]
        tot = [x + y for x, y in zip(tot, s)]
        print(f'{"pipeline/" + stage:22s} {pct(s[0], s[1]):>7s} {s[0]:5d}/{s[1]:<5d}'
              f' {pct(s[2], s[3]):>7s} {s[2]:5d}/{s[3]:<5d}')
    print(f'{"all":22s} {pct(tot[0], tot[1]):>7s} {tot[0]:5d}/{tot[1]:<5d}'
          f' {pct(tot[2], tot[3]):>7s} {tot[2]:5d}/{tot[3]:<5d}')
    print(f'per-file figures: {summary}')
    return 1 if failed else 0


def pct(a, b):
    return f'{100.0 * a / b:.1f}%' if b else '-'


if __name__ == '__main__':
    sys.exit(main())
