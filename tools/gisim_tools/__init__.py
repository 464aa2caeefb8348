"""What every gisim tool shares: finding gisim (locate), the command line (cli), the exit statuses
gisim uses and the check for Python modules a tool needs (cli.require)."""
