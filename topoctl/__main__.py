from topoctl.cli import main

raise SystemExit(main())
