from waiter_cli.cli import main

main()
