"""``navigation_scenarios`` (thesis Table 8): see :mod:`waiter_cli.campaigns.navigation`."""

from waiter_cli.campaigns.navigation import NavigationScenarios

KIND = NavigationScenarios()
