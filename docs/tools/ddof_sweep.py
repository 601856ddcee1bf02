# The emulator sweep of docs/two_mode_convergence.md: C40DDOF.C (`run --kernel ddof`) on
# bench variants; prints each run's mean of the last 10 % per mode (sorted by frequency).
# /tmp/inv/two.json is the beam without its third mode (see the doc).
import json, subprocess, sys, os
B='/work/wt-exp/target/release/c40emu'
two_modes = {"structure":{"kind":"beam","modes":None}}
def run(tag, args):
    out=f'/tmp/inv/{tag}'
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
 ('no3rd', ['--bench','beam2','--bench-config','/tmp/inv/two.json']),
 ('no3rd_noise0', ['--bench','beam2','--bench-config','/tmp/inv/two.json','--bench-set','sensors.noise_rms_v=[0,0]']),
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
