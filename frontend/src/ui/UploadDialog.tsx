/** Upload files or a whole folder (paths inside it kept) with a progress bar. */
import { Alert, Button, FileButton, Group, Modal, Progress, Stack, Text } from "@mantine/core";
import { useRef, useState } from "react";
import { errorText } from "../api/http";
import { uploadFiles } from "../api/workspace";

interface Props {
  opened: boolean;
  onClose: () => void;
  workspace: string;
  onUploaded: () => void;
}

export function UploadDialog({ opened, onClose, workspace, onUploaded }: Props) {
  const [progress, setProgress] = useState<number | null>(null);
  const [result, setResult] = useState<string | null>(null);
  const [error, setError] = useState<string | null>(null);
  const folder = useRef<HTMLInputElement | null>(null);

  const send = async (files: File[]) => {
    if (files.length === 0) return;
    setError(null);
    setResult(null);
    setProgress(0);
    try {
      const saved = await uploadFiles(workspace, files, setProgress);
      setResult(`Uploaded ${saved.length} file${saved.length === 1 ? "" : "s"}.`);
      onUploaded();
    } catch (e) {
      setError(errorText(e));
    } finally {
      setProgress(null);
    }
  };

  return (
    <Modal opened={opened} onClose={onClose} title="Upload">
      <Stack gap="xs">
        <Group>
          <FileButton multiple onChange={(files) => void send(files)}>
            {(props) => <Button {...props}>Files…</Button>}
          </FileButton>
          <Button variant="default" onClick={() => folder.current?.click()}>
            Folder…
          </Button>
          <input
            ref={(input) => {
              folder.current = input;
              input?.setAttribute("webkitdirectory", "");
            }}
            type="file"
            hidden
            multiple
            data-testid="upload-folder"
            onChange={(e) => void send(Array.from(e.currentTarget.files ?? []))}
          />
        </Group>
        {progress !== null && (
          <Progress value={progress * 100} animated aria-label="Upload progress" />
        )}
        {result && <Text size="sm">{result}</Text>}
        {error && <Alert color="red">{error}</Alert>}
      </Stack>
    </Modal>
  );
}
