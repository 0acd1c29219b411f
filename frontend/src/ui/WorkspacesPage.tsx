import {
  Alert,
  Anchor,
  Badge,
  Button,
  Container,
  Group,
  Stack,
  Table,
  Text,
  TextInput,
  Title,
} from "@mantine/core";
import { useEffect, useState, type FormEvent } from "react";
import type { Me, Workspace } from "@vizmo/shared-schema";
import { errorText } from "../api/http";
import { createWorkspace, listWorkspaces, logout } from "../api/workspace";
import { navigate } from "./navigation";

export function WorkspacesPage({ me, onLoggedOut }: { me: Me; onLoggedOut: () => void }) {
  const [workspaces, setWorkspaces] = useState<Workspace[] | null>(null);
  const [name, setName] = useState("");
  const [error, setError] = useState<string | null>(null);

  const refresh = () => listWorkspaces().then(setWorkspaces, (e: unknown) => setError(String(e)));
  useEffect(() => {
    void refresh();
  }, []);

  const create = async (event: FormEvent) => {
    event.preventDefault();
    try {
      const made = await createWorkspace(name);
      setName("");
      navigate({ page: "workspace", id: made.id, opened: {} });
    } catch (e) {
      setError(errorText(e));
    }
  };

  const open = (id: string) => navigate({ page: "workspace", id, opened: {} });

  return (
    <Container size="md" py="lg">
      <Stack>
        <Group justify="space-between">
          <Title order={2}>Workspaces</Title>
          <Group>
            <Anchor size="sm" onClick={() => navigate({ page: "navigator", campus: null })}>
              Campus navigator
            </Anchor>
            <Text size="sm">{me.user.username}</Text>
            <Button variant="subtle" onClick={() => logout().then(onLoggedOut)}>
              Log out
            </Button>
          </Group>
        </Group>
        {error && <Alert color="red">{error}</Alert>}
        <Table highlightOnHover data-testid="workspaces">
          <Table.Thead>
            <Table.Tr>
              <Table.Th>Name</Table.Th>
              <Table.Th>Description</Table.Th>
              <Table.Th>Role</Table.Th>
            </Table.Tr>
          </Table.Thead>
          <Table.Tbody>
            {(workspaces ?? []).map((w) => (
              <Table.Tr key={w.id}>
                <Table.Td>
                  <Anchor
                    href={`/workspaces/${encodeURIComponent(w.id)}`}
                    onClick={(e) => {
                      e.preventDefault();
                      open(w.id);
                    }}
                  >
                    {w.name}
                  </Anchor>
                </Table.Td>
                <Table.Td>{w.description}</Table.Td>
                <Table.Td>
                  <Badge variant="light">{w.role}</Badge>
                </Table.Td>
              </Table.Tr>
            ))}
          </Table.Tbody>
        </Table>
        {workspaces !== null && workspaces.length === 0 && (
          <Text c="dimmed">No workspaces yet.</Text>
        )}
        <Group component="form" onSubmit={create}>
          <TextInput
            placeholder="New workspace name"
            value={name}
            onChange={(e) => setName(e.currentTarget.value)}
            required
          />
          <Button type="submit">Create</Button>
        </Group>
      </Stack>
    </Container>
  );
}
