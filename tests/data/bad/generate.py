#!/usr/bin/env python3
"""Writes the malformed-input corpus: scenes/, samples/ and manifest.tsv beside this file.

Each manifest row is one case, tab-separated:  name, expected exit code, a fragment the message
(stderr) must contain ('-': none), and the command line after `wetgrain` (bash words; run_corpus.sh expands
{bad} = this directory, {data} = tests/data, {out} = a fresh output directory that must not
exist, {tmp} = a scratch directory, {earlier} = a directory holding an earlier run, {big} = a
2 MiB file of zeros, {huge} = a 300 MiB one (sparse), {fifo} = a named pipe, {interrupted:NAME} = an interrupted run holding
checkpoints/NAME.wgc). Rows with exit 0 are controls: the base scene and sample run,
so that every mutation fails because of what it changes. Regenerate with
    python3 tests/data/bad/generate.py
and commit what it writes (the corpus is data; CTest never runs this script).
"""
import os, shutil

HERE = os.path.dirname(os.path.abspath(__file__))
rows = []

def case(name, code, fragment, command):
    assert '\t' not in fragment and '\t' not in command
    rows.append((name, str(code), fragment or '-', command or '-'))

# ---------------------------------------------------------------- scenes
BASE = {
    'title': 'corpus base scene',
    'sample': '../samples/base.sample',
    'material': 'stiff',
}
BASE_SECTIONS = [('water', [('mode', 'uniform')]), ('path', [('segment', 'hold 1us')]), ('output', [('interval', '1us')])]

def scene_text(top=None, sections=None, drop=(), raw_append=''):
    top = dict(BASE, **(top or {}))
    lines = []
    for k, v in top.items():
        if k in drop: continue
        lines.append(f'{k} = {v}')
    secs = [(s, list(kv)) for s, kv in BASE_SECTIONS]
    for s, kv in (sections or {}).items():
        for entry in secs:
            if entry[0] == s:
                for k, v in kv:  # a key the base has is replaced, a new one appended
                    entry[1][:] = [(k2, v2) for k2, v2 in entry[1] if k2 != k]
                    entry[1].append((k, v))
                break
        else:
            secs.append((s, list(kv)))
    for s, kv in secs:
        kv = [(k, v) for k, v in kv if f'{s}.{k}' not in drop]
        if not kv: continue
        lines.append(f'[{s}]')
        lines += [f'{k} = {v}' for k, v in kv]
    return '\n'.join(lines) + '\n' + raw_append

def scene(name, code, fragment, text, extra=''):
    path = os.path.join(HERE, 'scenes', name + '.ini')
    with open(path, 'wb') as f:
        f.write(text.encode('latin-1') if isinstance(text, str) else text)
    case('scene_' + name, code, fragment, f'run {{bad}}/scenes/{name}.ini --quiet --out {{out}}{extra}')

def override(name, key, value, fragment, code=2, scene_name='base'):
    # A value given by --set, checked as a file's value is; the message names --set and the key.
    case('set_' + name, code, fragment, f"run {{bad}}/scenes/{scene_name}.ini --quiet --out {{out}} --set '{key}={value}'")

# ---------------------------------------------------------------- samples
# Three touching grains (a triangle, overlaps 1e-9 m) with their contact histories and menisci.
R = 1e-5
import math
P = [(0.0, 0.0), (2 * R - 1e-9, 0.0), (R - 0.5e-9, math.sqrt(3) * (R - 0.5e-9))]
def fmt(x): return repr(float(x))
def grain_line(k, x, y, r=R, extra=''):
    return f'{k} {fmt(x)} {fmt(y)} {fmt(r)} 0 0 0 0{extra}'
BASE_GRAINS = [grain_line(k, *P[k]) for k in range(3)]
BASE_CONTACTS = ['0 1 0 1e-09 1', '0 2 0 1e-09 1', '1 2 0 1e-09 1']

def sample_text(grains=None, contacts=None, header='wetgrain-sample 1', count=None, ccount=None, tail=''):
    g = BASE_GRAINS if grains is None else grains
    c = BASE_CONTACTS if contacts is None else contacts
    out = ['# corpus sample', header, f'grains {len(g) if count is None else count}']
    out += g
    out.append(f'contacts {len(c) if ccount is None else ccount}')
    out += c
    return '\n'.join(out) + '\n' + tail

def sample(name, code, fragment, text):
    path = os.path.join(HERE, 'samples', name + '.sample')
    with open(path, 'wb') as f:
        f.write(text.encode('latin-1') if isinstance(text, str) else text)
    case('sample_' + name, code, fragment, f'run {{bad}}/scenes/base.ini --quiet --out {{out}} --set sample={{bad}}/samples/{name}.sample')

def main():
    for d in ('scenes', 'samples', 'checkpoints'):
        shutil.rmtree(os.path.join(HERE, d), ignore_errors=True)
        os.makedirs(os.path.join(HERE, d))

    # Controls: the bases run (exit 0).
    with open(os.path.join(HERE, 'samples', 'base.sample'), 'w') as f:
        f.write(sample_text())
    scene('base', 0, '', scene_text())
    case('control_base_cvode', 0, '', 'run {bad}/scenes/base.ini --quiet --out {out} --set integrator=cvode')
    case('control_small_40', 0, '', 'run {bad}/scenes/base.ini --quiet --out {out} --set sample={data}/small_40.sample')

    # --- scene files: keys, sections, syntax
    scene('unknown_key', 2, 'unknown key', scene_text(sections={'water': [('moed', 'dry')]}))
    scene('misspelt_top', 2, 'did you mean', scene_text(top={'materail': 'stiff'}, drop=('material',)))
    scene('unknown_section', 2, 'unknown section [watr]', scene_text(raw_append='[watr]\nmode = dry\n'))
    scene('no_equals', 2, 'neither a key = value line', scene_text(raw_append='just words\n'))
    scene('empty_key', 2, 'has no key', scene_text(raw_append='= 3\n'))
    scene('duplicate_material', 2, 'duplicate key', scene_text(raw_append='[output]\nforce_threshold = 0.1\nforce_threshold = 0.2\n'))
    scene('missing_sample', 2, 'missing required key sample', scene_text(drop=('sample',)))
    scene('missing_material', 2, 'missing required key material', scene_text(drop=('material',)))
    scene('missing_segment', 2, 'missing required key path.segment', scene_text(drop=('path.segment',)))
    scene('bom', 2, 'byte-order mark', b'\xef\xbb\xbf' + scene_text().encode())
    scene('nul_in_title', 2, 'NUL (0x00)', scene_text(top={'title': 'a\x00b'}))
    scene('escape_in_title', 2, 'control character 0x1b', scene_text(top={'title': 'a\x1b[31mred'}))
    scene('bell_in_value', 2, 'control character 0x07', scene_text(sections={'water': [('contact_angle', '0\x07')]}))
    scene('del_in_key', 2, 'control character 0x7f', scene_text(raw_append='[output]\ninter\x7fval = 1us\n'))
    scene('material_choice', 2, 'expected one of stiff, soft', scene_text(top={'material': 'granite'}))
    scene('integrator_choice', 2, 'expected one of explicit, cvode', scene_text(top={'integrator': 'rk4'}))
    scene('water_mode_choice', 2, 'expected one of dry, uniform, liquid, full', scene_text(sections={'water': [('mode', 'wet')]}))
    scene('sample_missing_file', 2, 'cannot open the sample file', scene_text(top={'sample': 'nowhere.sample'}))
    scene('sample_dev_zero', 2, 'is a device', scene_text(top={'sample': '/dev/zero'}))
    scene('sample_dev_urandom', 2, 'is a device', scene_text(top={'sample': '/dev/urandom'}))
    scene('sample_directory', 2, 'is a directory', scene_text(top={'sample': '.'}))
    scene('sample_empty_value', 2, 'sample', scene_text(top={'sample': ''}))
    scene('sample_is_scene', 2, "expected 'wetgrain-sample 1'", scene_text(top={'sample': 'base.ini'}))
    scene('uniform_cvode_across_ssat', 2, 'across water.saturation_suction',
          scene_text(top={'integrator': 'cvode'}, sections={'path': [('segment', 'ramp 2us s=0')]}))
    scene('unloading_below_loading', 2, 'K_D >= K_N', scene_text(sections={'contact': [('unloading_stiffness', '100N/m')]}))

    # --- quantities: every way a number can be wrong, on a spread of keys
    bad_numbers = [
        ('hex', '0x1p-1', 'hexadecimal'), ('hex_upper', '0X10', 'hexadecimal'), ('inf', 'inf', 'not finite'),
        ('nan', 'nan', 'not finite'), ('minus_inf', '-infinity', 'not finite'), ('overflow', '1e999', 'not finite'),
        ('word', 'tight', 'not a number'), ('empty', '', 'empty value'), ('dot', '.', 'not a number'),
        ('comma_decimal', '0,5', "unknown unit ',5'"), ('two_numbers', '1 2', "unknown unit '2'"),
    ]
    keys = [('cvode.rtol', 'number'), ('output.interval', 'time'), ('path.initial_p', 'pressure'),
            ('water.contact_angle', 'angle'), ('contact.density', 'density'), ('boundary.thickness', 'length')]
    for kname, (key, _) in enumerate(keys):
        for label, value, fragment in bad_numbers:
            override(f'{key.replace(".", "_")}_{label}', key, value, fragment)
    # wrong dimensions and unknown units
    for key, value, fragment in [
        ('output.interval', '2kPa', 'is a pressure'), ('path.initial_p', '2us', 'is a time'),
        ('boundary.thickness', '2kg', 'is a mass'), ('water.contact_angle', '10um', 'is a length'),
        ('contact.normal_damping', '1Pa.s', 'dynamic viscosity'), ('contact.density', '2650kg', 'is a mass'),
        ('explicit.time_step', '5 furlongs', "unknown unit 'furlongs'"), ('path.initial_suction', '90kpa', "unknown unit 'kpa'"),
    ]:
        override(f'{key.replace(".", "_")}_unit_{value.replace(" ", "_").replace(".", "_")}', key, value, fragment)
    # out of range
    for key, value in [('cvode.rtol', '0'), ('cvode.rtol', '1'), ('cvode.rtol', '-1e-6'), ('water.contact_angle', '90deg'),
                       ('water.contact_angle', '-1deg'), ('output.force_threshold', '1'), ('explicit.local_damping', '1'),
                       ('explicit.density_scaling', '0.5'), ('equilibrium.unbalanced_force', '2'), ('path.initial_phi_mob', '90deg'),
                       ('contact.friction', '-0.1'), ('contact.density', '0'), ('output.interval', '0'), ('path.initial_p', '-1kPa'),
                       ('cvode.restart_step_fraction', '1.5'), ('contact.normal_stiffness', '0')]:
        override(f'range_{key.replace(".", "_")}_{value.replace("-", "m").replace(".", "p")}', key, value, 'out of range')
    # booleans and choices
    override('bool_word', 'explicit.allow_unstable', 'maybe', 'expected true or false')
    override('choice_normal_branch', 'cvode.normal_branch', 'both', 'expected one of auto, events, error_control')
    override('choice_refine', 'cvode.refine_solves', 'sometimes', 'expected one of auto, true, false')
    override('unknown_key', 'water.moed', 'dry', 'unknown key')
    case('set_no_equals', 2, 'expected key=value', "run {bad}/scenes/base.ini --quiet --out {out} --set water.mode")
    case('set_empty_key', 2, 'expected key=value', "run {bad}/scenes/base.ini --quiet --out {out} --set =dry")
    case('set_twice', 2, 'given twice', "run {bad}/scenes/base.ini --quiet --out {out} --set water.mode=dry --set water.mode=liquid")
    case('set_hash', 2, "contains '#'", "run {bad}/scenes/base.ini --quiet --out {out} --set 'title=a#b'")
    case('set_control', 2, 'control character', "run {bad}/scenes/base.ini --quiet --out {out} --set $'title=a\\x01b'")
    case('set_newline', 2, 'control character', "run {bad}/scenes/base.ini --quiet --out {out} --set $'title=a\\nb'")

    # --- loading-path segments
    for label, seg, fragment in [
        ('unknown_kind', 'jump 1us p=3kPa', ''), ('no_duration', 'ramp p=3kPa', ''), ('zero_duration', 'ramp 0us p=3kPa', 'zero'),
        ('negative_duration', 'ramp -1us p=3kPa', 'negative'), ('unknown_control', 'ramp 1us q=3kPa', "unknown control 'q'"),
        ('unit_apart', 'ramp 1 us p=3kPa', 'unit apart from its number'), ('hex_target', 'ramp 1us p=0x10', 'hexadecimal'),
        ('nan_target', 'ramp 1us p=nan', 'not finite'), ('hold_min_word', 'hold 1us min=soon', ''),
        ('empty', '', ''),
    ]:
        override(f'segment_{label}', 'path.segment', seg, fragment)

    # --- floors and ceilings: a run that would never end is refused before it starts
    for label, key, value, fragment in [
        ('step_1e-20', 'explicit.time_step', '1e-20s', 'expected at least 1e-15 s'),
        ('step_denormal', 'explicit.time_step', '1e-310', 'expected at least 1e-15 s'),
        ('step_zero', 'explicit.time_step', '0', 'out of range'),
        ('step_hex', 'explicit.time_step', '0x1p-28', 'hexadecimal'),
        ('step_unstable', 'explicit.time_step', '1e-6s', 'times the critical step'),
        ('flow_step_tiny', 'explicit.flow_time_step', '1e-20s', 'expected at least 1e-15 s'),
        ('output_interval_tiny', 'output.interval', '1e-15s', 'rows over the path'),
        ('snapshot_interval_tiny', 'output.snapshot_interval', '1e-14s', 'snapshots over the path'),
        ('cvode_max_step_tiny', 'cvode.max_step', '1e-20s', 'expected 0 (unlimited) or at least'),
        ('cvode_max_step_denormal', 'cvode.max_step', '4e-320', 'expected 0 (unlimited) or at least'),
    ]:
        override(f'limit_{label}', key, value, fragment)
    case('limit_cvode_max_step_count', 2, 'steps at least over the path',
         "run {bad}/scenes/base.ini --quiet --out {out} --set integrator=cvode --set cvode.max_step=1e-14s --set 'path.segment=hold 1ms'")
    case('limit_step_count', 2, 'steps over the path', "run {bad}/scenes/base.ini --quiet --out {out} --set explicit.time_step=1e-14s --set 'path.segment=hold 1ms'")
    case('limit_path_too_long', 2, 'of simulated time', "run {bad}/scenes/base.ini --quiet --out {out} --set 'path.segment=hold 1e6s'")

    # --- samples
    G = BASE_GRAINS
    sample('id_float', 2, "id the integer 1, found '1.0'", sample_text(grains=[G[0], '1.0' + G[1][1:], G[2]]))
    sample('id_half', 2, "id the integer 1, found '1.5'", sample_text(grains=[G[0], '1.5' + G[1][1:], G[2]]))
    sample('id_negative', 2, "found '-1'", sample_text(grains=[G[0], '-1' + G[1][1:], G[2]]))
    sample('id_skipped', 2, "id the integer 1, found '2'", sample_text(grains=[G[0], '2' + G[1][1:], G[2]]))
    sample('id_hex', 2, "found '0x1'", sample_text(grains=[G[0], '0x1' + G[1][1:], G[2]]))
    sample('id_plus', 2, "found '+1'", sample_text(grains=[G[0], '+1' + G[1][1:], G[2]]))
    sample('extra_column', 2, '(8 columns), found 9', sample_text(grains=[G[0], G[1] + ' 0', G[2]]))
    sample('missing_column', 2, '(8 columns), found 7', sample_text(grains=[G[0], G[1].rsplit(' ', 1)[0], G[2]]))
    sample('empty_grain_fields', 2, '(8 columns), found 1', sample_text(grains=[G[0], '1', G[2]]))
    for col, name in [(1, 'x'), (2, 'y'), (3, 'radius'), (4, 'angle'), (5, 'vx'), (6, 'vy'), (7, 'spin')]:
        for label, value in [('nan', 'nan'), ('inf', 'inf'), ('hex', '0x1p-17'), ('word', 'abc')]:
            fields = G[1].split(' ')
            fields[col] = value
            sample(f'{name}_{label}', 2, f'{name} a finite decimal number', sample_text(grains=[G[0], ' '.join(fields), G[2]]))
    sample('radius_zero', 2, 'a positive radius', sample_text(grains=[G[0], grain_line(1, *P[1], r=0.0), G[2]]))
    sample('radius_negative', 2, 'a positive radius', sample_text(grains=[G[0], grain_line(1, *P[1], r=-R), G[2]]))
    sample('radius_1000m', 2, 'a positive radius in [1e-9, 0.1] m, found 1000.0', sample_text(grains=[G[0], grain_line(1, *P[1], r=1000.0), G[2]]))
    sample('radius_tiny', 2, 'a positive radius in [1e-9, 0.1] m', sample_text(grains=[G[0], grain_line(1, *P[1], r=1e-12), G[2]]))
    sample('coinciding', 2, 'grains 0 (line 4) and 2 coincide', sample_text(grains=[G[0], G[1], grain_line(2, *P[0])], contacts=['0 1 0 1e-09 1']))
    sample('coinciding_first_two', 2, 'grains 0 (line 4) and 1 coincide', sample_text(grains=[G[0], grain_line(1, *P[0]), G[2]], contacts=[]))
    sample('deep_overlap', 2, 'overlap by', sample_text(grains=[G[0], grain_line(1, 0.5 * R, 0.0), G[2]], contacts=[]))
    sample('one_grain', 2, 'N >= 2', sample_text(grains=[G[0]], contacts=[]))
    sample('zero_grains', 2, 'N >= 2', sample_text(grains=[], contacts=[]))
    sample('grains_count_float', 2, "'grains N' with an integer N", sample_text(count='3.0'))
    sample('grains_count_word', 2, "'grains N'", sample_text(count='three'))
    sample('grains_count_extra', 2, "'grains N'", sample_text(count='3 4'))
    sample('grains_count_short', 2, 'contacts M', sample_text(count=2))
    sample('grains_count_long', 2, 'truncated', sample_text(count=4, contacts=[], ccount=0).replace('contacts 0\n', ''))
    sample('no_magic', 2, "'wetgrain-sample 1'", sample_text(header='grains-file 1'))
    sample('wrong_version', 2, "'wetgrain-sample 1'", sample_text(header='wetgrain-sample 2'))
    sample('magic_extra', 2, "'wetgrain-sample 1'", sample_text(header='wetgrain-sample 1 extra'))
    sample('empty_file', 2, 'truncated', '')
    sample('only_comments', 2, 'truncated', '# nothing\n# here\n')
    sample('truncated_grains', 2, 'truncated', '\n'.join(sample_text().split('\n')[:4]) + '\n')
    sample('truncated_contacts', 2, 'truncated', '\n'.join(sample_text().split('\n')[:8]) + '\n')
    sample('trailing_record', 2, 'the end of the file', sample_text(tail='0 1 0 1e-09 1\n'))
    sample('contacts_count_float', 2, "'contacts M'", sample_text(ccount='3.0'))
    sample('contacts_count_negative', 2, "'contacts M'", sample_text(ccount='-1'))
    sample('contact_not_touching', 2, 'contact 0-2: the grains do not touch', sample_text(grains=[G[0], G[1], grain_line(2, 0.0, 5 * R)], contacts=['0 1 0 1e-09 1', '0 2 0 1e-09 0']))
    sample('contact_far_history', 2, 'carries a spring history', sample_text(grains=[G[0], G[1], grain_line(2, 0.0, 5 * R)], contacts=['0 1 0 1e-09 1', '0 2 1e-10 0 1']))
    sample('contact_far_meniscus', 2, 'a meniscus across a gap', sample_text(grains=[G[0], G[1], grain_line(2, 0.0, 5 * R)], contacts=['0 1 0 1e-09 1', '0 2 0 0 1']))
    sample('contact_far_bare', 2, 'the row has no meniscus', sample_text(grains=[G[0], G[1], grain_line(2, 0.0, 5 * R)], contacts=['0 1 0 1e-09 1', '0 2 0 0 0']))
    sample('max_overlap_negative', 2, 'max_overlap = -1e-09', sample_text(contacts=['0 1 0 -1e-09 1', '0 2 0 1e-09 1', '1 2 0 1e-09 1']))
    sample('max_overlap_huge', 2, 'expected a value in [0, smaller radius', sample_text(contacts=['0 1 0 2e-05 1', '0 2 0 1e-09 1', '1 2 0 1e-09 1']))
    sample('max_overlap_nan', 2, 'max_overlap a finite decimal number', sample_text(contacts=['0 1 0 nan 1', '0 2 0 1e-09 1', '1 2 0 1e-09 1']))
    sample('xi_huge', 2, 'tangential_displacement = 1 m', sample_text(contacts=['0 1 1.0 1e-09 1', '0 2 0 1e-09 1', '1 2 0 1e-09 1']))
    sample('xi_hex', 2, 'tangential_displacement a finite decimal number', sample_text(contacts=['0 1 0x1p-30 1e-09 1', '0 2 0 1e-09 1', '1 2 0 1e-09 1']))
    sample('meniscus_two', 2, 'has_meniscus 0 or 1', sample_text(contacts=['0 1 0 1e-09 2', '0 2 0 1e-09 1', '1 2 0 1e-09 1']))
    sample('meniscus_word', 2, 'has_meniscus 0 or 1', sample_text(contacts=['0 1 0 1e-09 yes', '0 2 0 1e-09 1', '1 2 0 1e-09 1']))
    sample('contact_self', 2, 'with integers 0 <= i < j < 3', sample_text(contacts=['1 1 0 1e-09 1']))
    sample('contact_reversed', 2, 'with integers 0 <= i < j < 3', sample_text(contacts=['1 0 0 1e-09 1']))
    sample('contact_beyond', 2, 'with integers 0 <= i < j < 3', sample_text(contacts=['0 3 0 1e-09 1']))
    sample('contact_float_index', 2, "found '0.0 1'", sample_text(contacts=['0.0 1 0 1e-09 1']))
    sample('contacts_unsorted', 2, 'sorted by (i, j)', sample_text(contacts=['0 2 0 1e-09 1', '0 1 0 1e-09 1']))
    sample('contacts_repeated', 2, 'sorted by (i, j)', sample_text(contacts=['0 1 0 1e-09 1', '0 1 0 1e-09 1']))
    sample('contact_extra_column', 2, '(5 columns), found 6', sample_text(contacts=['0 1 0 1e-09 1 7', '0 2 0 1e-09 1', '1 2 0 1e-09 1']))
    sample('contact_missing_column', 2, '(5 columns), found 4', sample_text(contacts=['0 1 0 1e-09', '0 2 0 1e-09 1', '1 2 0 1e-09 1']))
    sample('nul_byte', 2, 'NUL (0x00)', sample_text().replace('# corpus sample', '# corpus\x00sample'))
    sample('escape_byte', 2, 'control character 0x1b', sample_text(tail='\x1b\n'))
    sample('form_feed', 2, 'control character 0x0c', sample_text().replace('grains 3', 'grains\x0c3'))

    # --- command lines and files
    case('cli_no_command', 2, 'give a command', '')
    case('cli_unknown_command', 2, "unknown command 'walk'", 'walk')
    case('cli_unknown_command_option', 2, "unknown command '--run'", '--run')
    case('cli_run_no_scene', 2, 'give a scene file', 'run --quiet')
    case('cli_run_two_scenes', 2, "unexpected argument '{bad}/scenes/base.ini'", 'run {bad}/scenes/base.ini {bad}/scenes/base.ini --quiet --out {out}')
    case('cli_run_stray_word', 2, "unexpected argument 'junk'", 'run {bad}/scenes/base.ini junk --quiet --out {out}')
    case('cli_run_unknown_option', 2, "unrecognised option '--outt'", 'run {bad}/scenes/base.ini --quiet --outt {out}')
    case('cli_run_short_option', 2, '-o', 'run {bad}/scenes/base.ini -o {out}')
    case('cli_run_missing_value', 2, "'--out'", 'run {bad}/scenes/base.ini --quiet --out')
    case('cli_scene_missing', 2, 'cannot open the scene file', 'run {bad}/scenes/nowhere.ini --quiet --out {out}')
    case('cli_scene_dev_zero', 2, 'is a device', 'run /dev/zero --quiet --out {out}')
    case('cli_scene_dev_null', 2, 'is a device', 'run /dev/null --quiet --out {out}')
    case('cli_scene_directory', 2, 'is a directory', 'run {bad}/scenes --quiet --out {out}')
    case('cli_scene_fifo', 2, 'is a pipe', 'run {fifo} --quiet --out {out}')
    case('cli_scene_too_large', 2, 'larger than 1048576 bytes', 'run {big} --quiet --out {out}')
    case('cli_sample_zeros', 2, 'NUL (0x00)', 'run {bad}/scenes/base.ini --quiet --out {out} --set sample={big}')
    case('cli_sample_too_large', 2, 'larger than 268435456 bytes', 'run {bad}/scenes/base.ini --quiet --out {out} --set sample={huge}')
    case('cli_sample_fifo', 2, 'is a pipe', 'run {bad}/scenes/base.ini --quiet --out {out} --set sample={fifo}')
    case('cli_control_in_argument', 2, 'control character', "run {bad}/scenes/base.ini --quiet --out $'{out}\\x07'")
    case('out_empty', 2, "--out '': an empty directory name", "run {bad}/scenes/base.ini --quiet --out ''")
    case('out_is_file', 2, 'exists and is not a directory', 'run {bad}/scenes/base.ini --quiet --out {bad}/scenes/base.ini')
    case('out_under_file', 2, 'cannot create directory', 'run {bad}/scenes/base.ini --quiet --out {bad}/scenes/base.ini/sub')
    case('out_dev_null', 2, 'exists and is not a directory', 'run {bad}/scenes/base.ini --quiet --out /dev/null')
    case('out_proc', 2, 'cannot', 'run {bad}/scenes/base.ini --quiet --out /proc/wetgrain-corpus')
    case('out_earlier_run', 2, 'holds an earlier run', 'run {bad}/scenes/base.ini --quiet --out {earlier}')
    case('out_overwrite_control', 0, '', 'run {bad}/scenes/base.ini --quiet --out {earlier} --overwrite')
    case('cli_print_layout_bad_scene', 2, 'unknown key', 'run {bad}/scenes/unknown_key.ini --print-layout')
    case('bridge_stray_word', 2, "unexpected argument 'junk'", 'bridge junk --r1 20um --r2 20um --suction 90kPa')
    case('bridge_hex', 2, 'hexadecimal', 'bridge --r1 0x1p-15 --r2 20um --suction 90kPa')
    case('bridge_nan', 2, 'not finite', 'bridge --r1 nan --r2 20um --suction 90kPa')
    case('bridge_negative_radius', 2, 'not a positive length', 'bridge --r1 -20um --r2 20um --suction 90kPa')
    case('bridge_missing_r1', 2, '--r1 is required', 'bridge --r2 20um --suction 90kPa')
    case('bridge_both', 2, 'both given', 'bridge --r1 20um --r2 20um --suction 90kPa --volume 1e-17m3')
    case('bridge_neither', 2, 'exactly one', 'bridge --r1 20um --r2 20um')
    case('bridge_wrong_unit', 2, 'is a pressure', 'bridge --r1 20kPa --r2 20um --suction 90kPa')
    case('bridge_deep_overlap', 2, 'as deep as the smaller sphere', 'bridge --r1 20um --r2 20um --gap -30um --suction 90kPa')
    case('bridge_angle', 2, 'outside [0, 90deg)', 'bridge --r1 20um --r2 20um --contact-angle 95deg --suction 90kPa')
    case('bridge_model', 2, 'young-laplace', 'bridge --r1 20um --r2 20um --suction 90kPa --model spline')
    case('bridge_table_stray', 2, "unexpected argument 'x'", 'bridge-table x')
    case('gen_seed_negative', 2, "--seed '-1'", 'generate-sample --seed -1 --grains 3 --out {tmp}/x.sample')
    case('gen_seed_hex', 2, "--seed '0x10'", 'generate-sample --seed 0x10 --grains 3 --out {tmp}/x.sample')
    case('gen_grains_one', 2, 'at least 3', 'generate-sample --grains 1 --out {tmp}/x.sample')
    case('gen_grains_huge', 2, 'at most 100000', 'generate-sample --grains 2000000000 --out {tmp}/x.sample')
    case('gen_grains_float', 2, "'3.5'", 'generate-sample --grains 3.5 --out {tmp}/x.sample')
    case('gen_no_out', 2, '--out is required', 'generate-sample --grains 3')
    case('gen_out_empty', 2, "--out ''", "generate-sample --grains 3 --out ''")
    case('gen_material', 2, 'expected stiff or soft', 'generate-sample --grains 3 --material clay --out {tmp}/x.sample')
    case('gen_stray', 2, "unexpected argument 'extra'", 'generate-sample extra --grains 3 --out {tmp}/x.sample')
    case('gen_integrator', 2, 'expected quasistatic or explicit', 'generate-sample --grains 3 --integrator implicit --out {tmp}/x.sample')
    case('gen_preload_one', 2, "--preload-fraction 1: expected a fraction in [0.5, 1)", 'generate-sample --grains 3 --preload-fraction 1 --out {tmp}/x.sample')
    case('gen_deposition_quasistatic', 2, 'add --integrator explicit', 'generate-sample --grains 3 --protocol deposition --out {tmp}/x.sample')
    case('gen_path_tolerance', 2, '--path-tolerance 0.5: expected a fraction of the skin in (0, 0.45]', 'generate-sample --grains 3 --path-tolerance 0.5 --out {tmp}/x.sample')
    case('gen_rest_chunk', 2, '--rest-chunk 0: expected a fraction of the creep window in (0, 1]', 'generate-sample --grains 3 --rest-chunk 0 --out {tmp}/x.sample')
    case('gen_skin', 2, '--skin 0.6: expected a fraction of the mean diameter in (0, 0.5]', 'generate-sample --grains 3 --skin 0.6 --out {tmp}/x.sample')
    case('gen_p_negative', 2, '--p -1kPa: expected a positive pressure', 'generate-sample --grains 3 --p -1kPa --out {tmp}/x.sample')
    case('gen_ramp_time_long', 2, '--ramp-time 20ms: expected a time in (0, 10 ms]', 'generate-sample --grains 3 --ramp-time 20ms --out {tmp}/x.sample')
    case('gen_linear_solver', 2, "--linear-solver 'superlu': expected auto, klu or umfpack", 'generate-sample --grains 3 --linear-solver superlu --out {tmp}/x.sample')
    case('gen_ordering', 2, "--ordering 'metis': expected amd or colamd", 'generate-sample --grains 3 --ordering metis --out {tmp}/x.sample')
    case('bench_unknown_study', 2, "unknown study 'nonsense'", 'bench nonsense')
    case('bench_no_scene', 2, '--scene is required', 'bench work-precision --out {out}')

    # --- checkpoints (--resume): refused by name; {interrupted:NAME} is a directory whose run.json
    # says interrupted and whose checkpoint.wgc is checkpoints/NAME.wgc
    def hexs(text): return text.encode().hex()
    fmt = 2  # include/wetgrain/io/checkpoint.hpp, checkpoint_format
    ours = f'wetgrain-checkpoint {fmt}\nrun.program t ' + hexs('wetgrain 0.1.0') + '\n'
    checkpoints = {
        'not_a_checkpoint': ('# a sample?\nwetgrain-sample 1\n', f"expected 'wetgrain-checkpoint {fmt}'"),
        'empty': ('', 'empty file'),
        'format_1': ('wetgrain-checkpoint 1\nend\n', 'written by another version of wetgrain'),
        'other_version': (f'wetgrain-checkpoint {fmt}\nrun.program t ' + hexs('wetgrain 9.9.9') + '\nend\n',
                          "run.program = 'wetgrain 9.9.9': written by another version"),
        'truncated': (ours, "no 'end' line: the checkpoint is truncated"),
        'bad_kind': (ours + 'run.scene x 1 2\nend\n', "expected 'key d|i|t ...'"),
        'bad_count': (ours + 'run.times d 3 3ff0000000000000\nend\n', '1 values for a count of 3'),
        'repeated_record': (ours + 'run.program t 00\nend\n', 'a record given twice'),
        'after_end': (ours + 'end\nrun.scene t 00\n', "text after 'end'"),
        'missing_scene': (ours + 'end\n', "no record 'run.scene'"),
        'no_program': (f'wetgrain-checkpoint {fmt}\nend\n', "no record 'run.program'"),
        'nul_scene': (ours + 'run.scene t 00\nrun.overrides t \nend\n', 'holds a control character'),
    }
    os.makedirs(os.path.join(HERE, 'checkpoints'), exist_ok=True)
    for name, (text, fragment) in checkpoints.items():
        with open(os.path.join(HERE, 'checkpoints', name + '.wgc'), 'w') as f:
            f.write(text)
        case('checkpoint_' + name, 2, fragment, f'run --resume {{interrupted:{name}}} --quiet')
    case('resume_empty_dir_name', 2, "--resume '': an empty directory name", "run --resume '' --quiet")
    case('resume_no_run_json', 2, 'no run.json', 'run --resume {tmp} --quiet')
    case('resume_complete_run', 2, 'the run is complete', 'run --resume {earlier} --quiet')
    case('resume_no_checkpoint', 2, 'cannot open the checkpoint', 'run --resume {interrupted:} --quiet')
    case('resume_with_scene', 2, 'expected --resume DIR alone', 'run {bad}/scenes/base.ini --resume {tmp} --quiet')
    case('resume_with_set', 2, 'expected --resume DIR alone', 'run --resume {tmp} --set water.mode=dry --quiet')
    case('resume_with_out', 2, 'expected --resume DIR alone', 'run --resume {tmp} --out {out} --quiet')
    case('resume_missing_value', 2, "'--resume'", 'run --resume')

    # --- divergence: numerical failures exit 1 and say where
    case('diverge_energy_26ns', 1, 'kinetic energy', "run {data}/small_loading.ini --quiet --out {out} --set explicit.time_step=26ns --set explicit.allow_unstable=true")
    case('diverge_jump_300ns', 1, 'diverged at t = ', "run {data}/small_loading.ini --quiet --out {out} --set explicit.time_step=300ns --set explicit.allow_unstable=true")

    with open(os.path.join(HERE, 'manifest.tsv'), 'w') as f:
        f.write('# name\texit\tmessage fragment\tcommand after `wetgrain` (see generate.py)\n')
        for r in rows:
            f.write('\t'.join(r) + '\n')
    print(f'{len(rows)} cases, {sum(1 for r in rows if r[1] != "0")} malformed')

if __name__ == '__main__':
    main()
