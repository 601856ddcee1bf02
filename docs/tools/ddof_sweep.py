# The emulator sweep of docs/two_mode_convergence.md: C40DDOF.C (`run --kernel ddof`) on
# bench variants; prints each run's mean of the last 10 % per mode (sorted by frequency).
# Run from the repository root after `cargo build --release` (or set C40EMU); outputs go to
# $SWEEP_DIR (default /tmp/ddof-sweep). two.json there is the beam without its third mode.
import json, math, subprocess, sys, os
B = os.environ.get('C40EMU', 'target/release/c40emu')
D = os.environ.get('SWEEP_DIR', '/tmp/ddof-sweep')
os.makedirs(D, exist_ok=True)
def beam_shape(n, xi):
    b = [1.875104, 4.694091, 7.854757][n - 1]
    s = (math.cosh(b) + math.cos(b)) / (math.sinh(b) + math.sin(b)); x = b * xi
    return math.cosh(x) - math.cos(x) - s * (math.sinh(x) - math.sin(x))
nm = 1 / math.sqrt(0.098 * 0.75 * 40 * 0.45359237)  # 1/sqrt(rho A L), kg (structure.rs)
json.dump({"structure": {"kind": "beam", "modes": [
    {"freq_hz": 11.0, "zeta": 0.010, "shape": [beam_shape(1, 0.5) * nm, beam_shape(1, 1) * nm]},
    {"freq_hz": 50.0, "zeta": 0.021, "shape": [beam_shape(2, 0.5) * nm, beam_shape(2, 1) * nm]}]}},
    open(f'{D}/two.json', 'w'))
def run(tag, args):
    out=f'{D}/{tag}'
    r=subprocess.run([B,'run','--kernel','ddof','--no-plots','--no-progress','--out',out]+args,capture_output=True,text=True)
    if r.returncode!=0:
        print(tag,'FAILED',r.stderr[-300:]); return
    j=json.load(open(out+'/PCDDOF.json'))
    ms=[]
    for m in j['modes']:
        a=m['average']; ms.append((a['f_hz'],a['zeta'],a['modal_constant']))
    ms.sort(key=lambda t: t[0] if t[0] is not None else 1e9)
    s=' | '.join(f"f={m[0]:.2f} z={m[1] if m[1] is None else round(m[1],4)} A={m[2] if m[2] is None else round(m[2],3)}" for m in ms)
    print(f"{tag:28s} {s}", flush=True)
cases = [
 ('base_a0.1', ['--bench','beam2']),
 ('a0.03', ['--bench','beam2','--set','alpha=0.03']),
 ('a0.01', ['--bench','beam2','--set','alpha=0.01']),
 ('a0.001', ['--bench','beam2','--set','alpha=0.001']),
 ('seed1', ['--bench','beam2','--seed','1']),
 ('seed2', ['--bench','beam2','--seed','2']),
 ('noise0', ['--bench','beam2','--bench-set','sensors.noise_rms_v=[0,0]']),
 ('noise0_a0.01', ['--bench','beam2','--bench-set','sensors.noise_rms_v=[0,0]','--set','alpha=0.01']),
 ('no3rd', ['--bench','beam2','--bench-config',f'{D}/two.json']),
 ('no3rd_noise0', ['--bench','beam2','--bench-config',f'{D}/two.json','--bench-set','sensors.noise_rms_v=[0,0]']),
 ('drive_unfilt', ['--bench','beam2','--bench-set','excitation.cutoff_hz=null']),
 ('drive20', ['--bench','beam2','--bench-set','excitation.cutoff_hz=20']),
 ('force0.1', ['--bench','beam2','--bench-set','sensors.force_v_per_n=0.1']),
 ('force0.01', ['--bench','beam2','--bench-set','sensors.force_v_per_n=0.01']),
 ('beam2-55', ['--bench','beam2-55']),
 ('2dof', ['--bench','2dof']),
 ('2dof_a0.01', ['--bench','2dof','--set','alpha=0.01']),
 ('long_a0.01', ['--bench','beam2','--set','alpha=0.01','--kernel-opt','record_points=10000']),
 ('filteroff', ['--bench','beam2','--kernel-opt','filter=off']),
]
sel=sys.argv[1:]
for t,a in cases:
    if sel and t not in sel: continue
    run(t,a)
