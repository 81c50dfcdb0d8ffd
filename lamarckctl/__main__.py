from lamarckctl.cli.main import main

main()
