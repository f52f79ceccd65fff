"""Verification campaigns (`tecs-cosim campaign`): the scenarios' requirements checked over a grid or
random samples of trim points, masses and FMU parameters, one co-simulation per case and scenario,
on Dask. The manual is the README's "Envelope-wide campaigns".

Modules, each importing only those listed before it:

- `table`: the result table `cases.csv`, read back to resume;
- `spec`: the campaign file (TOML) and its checks;
- `cases`: the cases of a campaign and the overrides that fly a scenario at one;
- `flight`: one case flown on a worker, its row of figures;
- `hostile`: the kind `hostile`: hostile-setpoint flights from a seed, their file, cases and task,
  judged by `tecs_cosim.flight_properties`, and the regression case files of the failures;
- `cluster`: the Dask client;
- `run`: a campaign run, from the cases not yet in the table to the table;
- `summary`: counts and worst cases;
- `plots`: the heat maps;
- `cli`: the subcommand.
"""
