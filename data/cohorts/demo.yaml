# The demo cohort: 3 tricuspid (TAV) and 3 bicuspid (BAV) synthetic patients of varied size
# and phenotype, made from the specifications in demo/ (`valvesim synth`) into
# cohort/demo/patients/ on the first run, then run at preview fidelity and compared
# (docs/cohort.md):
#   valvesim cohort data/cohorts/demo.yaml                  # cohort/demo/cohort.html
#   valvesim cohort data/cohorts/demo.yaml --end-time 0.005 # a quick look
name: demo
patients:
  - {synth: demo/tav-21mm.yaml, group: TAV}
  - {synth: demo/tav-24mm.yaml, group: TAV}
  - {synth: demo/tav-27mm.yaml, group: TAV}
  - {synth: demo/bav-rl-raphe.yaml, group: BAV}
  - {synth: demo/bav-rn.yaml, group: BAV}
  - {synth: demo/bav-two-sinus.yaml, group: BAV}
run:
  fidelity: preview
