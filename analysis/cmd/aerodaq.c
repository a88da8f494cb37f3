/*
 * aerodaq.c - the front end: a flat dispatch over the registered commands
 * (sigrok-cli / git style: `aerodaq COMMAND [OPTIONS]`).
 */
#include <stdio.h>
#include <string.h>

#include "analysis/cmd/cli.h"

static void print_usage(FILE *out)
{
	size_t n;
	const struct ad_command *const *cmds = ad_command_list(&n);

	fprintf(out,
		"Usage: aerodaq COMMAND [OPTIONS] [ARGS]\n"
		"       aerodaq help [COMMAND]\n"
		"       aerodaq --version\n\n"
		"Static-test stand and wind-tunnel balance acquisition, analysis,\n"
		"motor/vehicle database and flight prediction.\n\n"
		"Commands:\n");
	for (size_t i = 0; i < n; i++)
		fprintf(out, "  %-12s %s\n", cmds[i]->name, cmds[i]->summary);
	fprintf(out, "\nRun 'aerodaq help COMMAND' or 'aerodaq COMMAND --help' "
		     "for a command's options.\nThe manual pages are in docs/man/.\n");
}

static int run_help(int argc, char **argv)
{
	const struct ad_command *cmd;

	if (argc < 2) {
		print_usage(stdout);
		return 0;
	}
	cmd = ad_command_find(argv[1]);
	if (!cmd) {
		fprintf(stderr, "aerodaq: no such command '%s'\n", argv[1]);
		print_usage(stderr);
		return 2;
	}
	cli_help(cmd->spec, stdout);
	return 0;
}

int main(int argc, char **argv)
{
	const struct ad_command *cmd;

	if (argc < 2) {
		print_usage(stderr);
		return 2;
	}
	if (strcmp(argv[1], "--help") == 0 || strcmp(argv[1], "-h") == 0 ||
	    strcmp(argv[1], "help") == 0)
		return run_help(argc - 1, argv + 1);
	if (strcmp(argv[1], "--version") == 0 || strcmp(argv[1], "-V") == 0) {
		printf("aerodaq %s\n", AD_VERSION);
		return 0;
	}
	cmd = ad_command_find(argv[1]);
	if (!cmd) {
		fprintf(stderr, "aerodaq: no such command '%s'\n\n", argv[1]);
		print_usage(stderr);
		return 2;
	}
	cli_set_command(cmd->name);
	cli_install_log(0);
	/* --help anywhere before "--" prints the command's help (from its table). */
	for (int i = 2; i < argc && strcmp(argv[i], "--") != 0; i++)
		if (strcmp(argv[i], "--help") == 0 || strcmp(argv[i], "-h") == 0) {
			cli_help(cmd->spec, stdout);
			return 0;
		}
	/* The manual page's SYNOPSIS from the same table (tests/cli/test_options.sh). */
	if (argc == 3 && strcmp(argv[2], "--synopsis") == 0) {
		cli_synopsis(cmd->spec, stdout);
		return 0;
	}
	/* Its options and their old spellings, for docs/options.md (the same test). */
	if (argc == 3 && strcmp(argv[2], "--option-list") == 0) {
		cli_option_list(cmd->spec, stdout);
		return 0;
	}
	return cmd->main(argc - 1, argv + 1);
}
