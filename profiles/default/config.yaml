cores: 2
printshellcmds: false
rerun-incomplete: true
keep-going: false
show-failed-logs: true
force-use-threads: true   # run: jobs (simulate, benchmark, stress) execute in this process: the engine is imported once (docs/performance.md)
scheduler: greedy        # the ILP scheduler solves a MILP (a cbc subprocess) every round: slower here, no better plan for 2 cores
