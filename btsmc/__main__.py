from btsmc.cli.main import entry

entry()
