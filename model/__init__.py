"""The symbolic models of railway vehicles, assembled from components.

Nothing here is numeric: ``model.vehicles.build_model(name)`` returns a vehicle's
energies, dissipation function and generalized forces as sympy expressions,
summed from the rigid bodies, suspension elements and wheelsets of
``model.components`` (``model.assembly``); ``codegen`` turns them into
equations of motion and compiled code. The submodules ``coordinates`` and
``parameters`` are plain data and import without sympy.
"""
