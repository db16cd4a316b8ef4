"""What a model file says, turned into a :class:`~sus_cli.model.compiled.CompiledModel`.

Reading (YAML with positions, ``extends``, bundled models), the schema, parameters,
mirroring, frames and the compiler that builds the energy terms of :mod:`sus_cli.mechanics`.
"""
