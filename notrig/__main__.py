from notrig.linter.cli import main

raise SystemExit(main())
