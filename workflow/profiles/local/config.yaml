# snakemake --profile workflow/profiles/local: every job on this machine, as many at once as cores.
cores: 2
rerun-incomplete: true
printshellcmds: true
