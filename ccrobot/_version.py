"""The package version, in a leaf module that imports nothing of ccrobot.

Lower layers import ``__version__`` from here rather than from the top-level
package, whose ``__init__`` pulls in the model layer.
"""

__version__ = "0.1.0"
