"""What the LAMMPS tests read of a log: the thermo rows of its one run."""


def thermo_rows(path, width):
    """The rows after the log's first 'Step' header, each `width` numbers with the step first,
    up to the first line that is not one (the run's 'Loop time')."""
    lines = open(path).read().splitlines()
    start = next(k for k, l in enumerate(lines) if l.split()[:1] == ["Step"]) + 1
    rows = []
    for line in lines[start:]:
        f = line.split()
        if len(f) != width or not f[0].isdigit():
            break
        rows.append([float(x) for x in f])
    return rows
