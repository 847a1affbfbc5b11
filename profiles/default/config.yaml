cores: 2
printshellcmds: false
rerun-incomplete: true
keep-going: false
show-failed-logs: true
force-use-threads: true   # every rule is a run: job; they execute in this process, which imports the engine once (docs/pipeline.md)
scheduler: greedy        # the ILP scheduler solves a MILP (a cbc subprocess) every round: slower here, no better plan for 2 cores
