"""The plant written as a PythonFMU, and its build."""
